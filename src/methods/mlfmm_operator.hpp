#pragma once
// mlfmm's operator (methods/mlfmm.hpp), private to its sources: the class,
// its setup (mlfmm_setup.cpp: the tree, the traversal's lists and the plans
// of the passes), its passes (mlfmm_passes.cpp: P2P, P2M, M2M, M2L, P2L,
// L2L, L2P and M2P over those lists, one apply) and its metrics
// (mlfmm_metrics.cpp). Each file explicitly instantiates, for float and
// double, its members that other files reach (the constructor, the
// virtual functions); the rest are used only where they are defined.

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "boxes/admissibility.hpp"
#include "boxes/normal_split.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "methods/box_layout.hpp"
#include "methods/chebyshev.hpp"
#include "methods/dual_tree.hpp"
#include "methods/far_field_occlusion.hpp"
#include "methods/flat_leaves.hpp"
#include "methods/fmm_passes.hpp"
#include "methods/in_plane_lists.hpp"
#include "methods/leaf_weights.hpp"
#include "methods/m2l_kernel.hpp"
#include "methods/m2l_offsets.hpp"
#include "methods/m2l_per_offset.hpp"
#include "methods/mixed_pairs.hpp"
#include "methods/mlfmm.hpp"
#include "methods/morton_partition.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/occluded_lists.hpp"
#include "methods/planar_nodes.hpp"
#include "methods/zero_by_shape.hpp"
#include "methods/zero_chunks.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

template <typename Real>
class MlfmmOperator final : public GatherOperator, public FarFieldOcclusion {
 public:
  MlfmmOperator(const Patches& patches, const MlfmmOptions& options, const ShapeFacing* facing);

  std::string name() const override { return "mlfmm"; }

  // The groups are the tree's nodes (group g = node g), by patch id: they
  // nest; the pair blocks name leaves only.
  PatchGroups groupsForVisibility() const override;

  // Every far entry classified once, the partial ones refined over the
  // tree (methods/occluded_lists.hpp); the exact hidden check only for
  // pairs of at most a leaf pair's patch pairs, where its rays are those
  // the refined pairs' P2P would need anyway.
  FarFieldOcclusionResult occludeFarField(const FarFieldClassifier& classifier) override;

  // The same by blocks: the proofs, then screens, classify (fewer
  // ray), so every pair they cannot settle is refined to leaf blocks
  FarFieldOcclusionResult occludeFarFieldByBlocks(const FarFieldClassifier& classifier) override;

  void apply(const RgbField& x, RgbField& y) override;

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  std::size_t setupBytes() const override;

  nlohmann::json parameters() const override;

 private:
  static size_t at(int i) { return static_cast<size_t>(i); }

  // The MPI partition estimate of the metrics (morton_partition.hpp), made
  // on the first call for these lists: it walks every list row for six rank
  // counts (about 20 CPU-seconds on A at 1e6), and the CLI reads
  // parameters() several times a solve. Not thread-safe (nor is
  // parameters()): one caller at a time.
  const nlohmann::json& partition() const;

  // The far passes' costs for the traversal's choices (dual_tree.hpp)
  FarCosts farCosts() const {
    // With source moments a P2P pair costs about 2.5 point pairs (scene B
    // at N = 1e6), but pricing the far passes that much lower gained
    // nothing measured: at N = 2e5 A and B applied in the same time, and on
    // A at 1e6 it moved work from P2P (21.9 -> 18.4 s) to M2L and M2P
    // (2.1 -> 6.4 s) for the same whole apply. The point rule's prices are kept
    FarCosts c{options_.tensorCost, options_.m2lCostShare};
    c.p2l = !options_.sourceMoments;  // P2L's sources would need the kernel's Hessian
    c.minFarGap = minFarGap_;         // far pairs beyond the moment term's ramp
    return c;
  }

  // How often the M2L entries share an operator (methods/m2l_offsets.hpp):
  // counted once per list of far entries (planM2l clears it), when asked
  const M2lOffsetCount& m2lOffsets() const;

  // The patches in tree row order for the mixed pairs' exact check
  RowPatches rowPatches(const Patches& patches, const KernelFrame& frame,
                        const Vec3Field& centres) const;

  // w per row: the option's bound, or the scene's
  std::vector<double> rowBounds(const Patches& patches) const;

  // occludeFarField(ByBlocks)
  FarFieldOcclusionResult occlude(const FarFieldClassifier& classifier, bool blocks);

  // The carried band (methods/band_model.hpp): each row's band edge, and
  // the sources as points for the P2P pairs beyond every edge.
  void carryBand();

  // The P2P lists compiled against the patch rows, and their targets: with
  // the band carried, the leaf pairs beyond every source's band edge apart,
  // as point pairs.
  void compileDirect();

  // Which nodes carry multipoles (the far sources and everything below
  // them: M2M needs all children) and locals (the far targets and below:
  // L2L pushes to the leaves), their storage slots, and the per-level work.
  void planFarField();

  Real* multipole(int node) { return multipoles_.data() + at(mSlot_[at(node)]) * at(9 * points_); }
  Real* local(int node) { return locals_.data() + at(lSlot_[at(node)]) * at(9 * points_); }
  using Block = Eigen::Map<Eigen::Matrix<Real, Eigen::Dynamic, 9>>;

  // P2M: M_a = sum_j S_a(c_j) (A_j / pi) x_j n_j, 3 channels x 3 components,
  // per leaf as one product W^T Q (W: the rows' weights, #rows by P, or
  // factored on a flat leaf; Q: the
  // rows' 9 values), which vectorises where a loop over points and
  // components per row did not.
  void p2m();

  bool isPlanar(int node) const { return !planar_.empty() && planar_.planar[at(node)]; }

  // n . B per channel (P by 3) for a planar node's normal n and a block B of
  // 9 columns (channel x component)
  template <typename B>
  Eigen::Matrix<Real, Eigen::Dynamic, 3> normalDot(int node, const B& block) const;

  // n (x) m: the 9 columns (channel x component) n_d m_ch of a planar
  // node's normal n and values m (P by 3), normalDot's other way
  Eigen::Matrix<Real, Eigen::Dynamic, 9> normalOuter(
      int node, const Eigen::Matrix<Real, Eigen::Dynamic, 3>& m) const;

  // body(leaf, first row, rows, the rows' weights, a scratch #rows by 9)
  // for every leaf of `leaves`, in parallel, each thread with its own
  // weights and scratch.
  using RowWeights = LeafWeightMatrix<Real>;
  using Values = Eigen::Matrix<Real, Eigen::Dynamic, 9>;
  template <class Body>
  void overLeaves(const std::vector<int>& leaves, bool moments, Body body);

  // The interpolation weights of a leaf's rows, #rows by P: S_a(c_r), or
  // with moments (P2M under the moment rule) S_a(c_r) + 1/2 M_r : Hess S_a(c_r),
  // the moment rule applied to the interpolated kernel (M in the kernel
  // frame, so the cell's 1/h^2). A flat leaf's are its factored weights
  // (methods/flat_leaves.hpp): #rows by p^2, or 3 p^2 with moments. All
  // rows at once (methods/leaf_weights.hpp); rows and axes are scratch.
  void leafWeights(int leaf, bool moments, LeafRows<Real>& rows, std::vector<Real>& axes,
                   RowWeights& out) const;

  // M2M, finest inner level first: a parent's multipole from its children's.
  void m2m();

  // The per-offset operators (methods/m2l_per_offset.hpp), unless M2L is on the fly
  void planM2l();

  // M2L: L_a += sum_b d (d . M_b) / r^4, d = y_b - x_a (source point minus
  // target point), for every far pair, each target's sources in list order
  // (after the per-offset operators' entries, when there are any).
  void m2l();

  void m2lPair(int target, int source);

  // P2L: L_a += sum_j d (d . n_j) w_j / r^4, d = c_j - x_a, for the
  // patches of every source leaf in the target's P2L list.
  void p2l();

  // M2P: y_i -= n_i . sum_b d (d . M_b) / r^4, d = y_b - c_i, for the
  // multipoles of every source in the target leaf's M2P list.
  void m2p(RgbField& ys);

  // L2L, coarsest level first: a child's local += its parent's, interpolated.
  void l2l();

  // L2P: y_i -= n_i . sum_a S_a(c_i) L_a, per channel; per leaf as one
  // product W L (W: the rows' weights, #rows by P, or factored on a flat
  // leaf), as P2M.
  void l2p(RgbField& ys);

  void setupLap(const char* name, Timer& timer);

  void lap(const char* stage, Timer& timer);

  MlfmmOptions options_;
  ChebyshevBasis basis_;
  int points_;
  NormalSplitTree split_;
  NodeBoxes boxes_;  // the nodes' bounds, for the clamps of pairs refined by visibility
  DualTreeLists lists_;
  mutable std::optional<nlohmann::json> partition_;  // partition(), once per lists_
  PointCloud<Real> cloud_;
  SourceWeights<Real> weights_;
  NodeRows patchRows_;
  PlanarNodes planar_;  // empty unless options_.planarNodes
  FlatLeaves flat_;     // empty unless options_.flatLeaves (and planarNodes)
  std::vector<Ranges> directSources_;
  // The carried band (carryBand): each sorted row's band edge, the sources
  // without moments, and the P2P lists beyond every edge (empty otherwise)
  std::vector<double> rowReach_;
  // With source moments: each sorted row's size (kernel frame) and each
  // node's least far gap (FarCosts::minFarGap); empty otherwise
  std::vector<double> rowSize_, minFarGap_;
  PointCloud<Real> pointCloud_;
  std::vector<Ranges> directPointSources_;
  std::vector<int> directPointTargets_;
  Index directPointEntries_ = 0;
  // The moment P2P list's sources in coordinate planes, one list per plane
  // (methods/in_plane_lists.hpp; empty without moments or flat leaves)
  struct InPlaneRun {
    SourcePlane plane;
    std::vector<Ranges> sources;
    std::vector<int> targets;
    Index entries = 0;
  };
  std::vector<InPlaneRun> inPlane_;
  Index inPlaneEntries() const {
    Index n = 0;
    for (const InPlaneRun& run : inPlane_) n += run.entries;
    return n;
  }
  ZeroChunkCounts zeroChunks_;  // what dropZeroChunks took from the P2P lists
  double zeroChunksSeconds_ = 0.0;
  std::vector<int> directTargets_, farTargets_, p2lTargets_, m2pTargets_, p2mLeaves_, l2pLeaves_;
  std::vector<std::vector<int>> m2mLevels_,
      l2lLevels_;  // inner nodes with multipoles; nodes taking their parent's local
  std::vector<int> mSlot_, lSlot_, octant_;
  int multipoleNodes_ = 0, localNodes_ = 0;
  std::vector<Real> multipoles_, locals_;  // per slot: 9 columns (channel x component) of P points
  std::array<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>, 8> m2m_;
  UnitAxes<Real> unit_{basis_};  // the basis' unit grid in Real (basis_ is declared first)
  double setupSeconds_ = 0.0;
  std::unique_ptr<MixedPairBudget> budget_;           // null with --mixed-tol 0
  std::unique_ptr<ZeroByShape> byShape_;              // null when options_.zeroByShape is off
  std::vector<DroppedSelfPair> droppedSelf_;  // the shape pairs dropped before the traversal
  mutable std::optional<M2lOffsetCount> m2lOffsets_;  // m2lOffsets(), of lists_.far
  std::unique_ptr<M2lPerOffset<Real>>
      perOffset_;  // null unless options_.m2lPerOffsetMinEntries > 0
  double lastMixedBound_ = 0.0;
  std::vector<StageTime> stages_, setupStages_;
  nlohmann::json farVisibility_;  // the far field's classes once occludeFarField ran
};

}  // namespace radfmm
