#pragma once
// mlfmm (issue 11, parts 4-5): a multi-level FMM over the normal-split
// adaptive octree (boxes/normal_split.hpp), with clamp-aware admissibility
// (boxes/admissibility.hpp) and a dual-tree traversal (methods/dual_tree.hpp):
//
//   zero pairs     dropped (exact): by the nodes' shapes (two nodes of one
//                  sphere, methods/zero_by_shape.hpp), or by their bounds
//   facing, far    the smooth kernel (10), F_ij = -A_j n_i^T T(d) n_j,
//                  through Chebyshev interpolation (methods/chebyshev.hpp):
//                  P2M (A_j x_j n_j onto each leaf's p^3 points), M2M, M2L
//                  (the 3x3 tensor T between two nodes' points: precomputed
//                  per offset by default, methods/m2l_per_offset.hpp, or
//                  on the fly), L2L, L2P (contracted with n_i)
//   mixed, cheap   admitted by the error criterion of methods/mixed_pairs.hpp:
//                  dropped, or through the far field as facing, while each
//                  receiver's error budget (--mixed-tol) lasts
//   the rest       P2P by Eq. (2) (kernel/p2p.hpp), at the leaves
//
// The near-field rules of methods/near_field_correction.hpp are added on
// top by makeOperator, as for every method. Under --visibility its far
// entries are classified and the partial ones refined over the tree
// (methods/occluded_lists.hpp, through methods/far_field_occlusion.hpp).

#include <memory>
#include <string>

#include "methods/band_model.hpp"
#include "methods/chebyshev.hpp"
#include "methods/direct.hpp"
#include "methods/dual_tree.hpp"
#include "methods/form_factor_rule.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

// Defaults chosen by measurement (README, "mlfmm"): leaf size and order
// together set the time; order and theta the error. Leaves of 256 and
// theta 0.6 with per-offset M2L (kDefaultM2lMode): on scene B at N = 1e6
// (default rule, 2 threads) 0.68 s an apply against 0.92 s at theta 0.5
// and 0.63 s at 0.7, whose largest error at N = 2e4 under the point rule
// is 3.4e-4 (0.6: 1.5e-4, 0.5: 3.7e-5); at 1e6 all three give 4.5e-5
// (README, "Defaults"). Leaves of 64 (the first default) made P2P and
// M2L's entries the apply's cost.
constexpr int kDefaultLeafSize = 256;
constexpr int kDefaultChebyshevOrder = 5;
constexpr double kDefaultTheta = 0.6;
// The mixed pairs' error budget per receiver, in units of y = F x (the
// radiosity's): 1e-4 is a fortieth of the seed's visible 1/255 and a third
// of issue 11's largest-error target on scene B; 0 refines every mixed
// pair exactly (measured in the README, "mlfmm").
constexpr double kDefaultMixedTolerance = 1e-4;

// Covered entries per task of the per-offset M2L (the unit of the
// threads' work, methods/m2l_per_offset.hpp): enough that a task's batches
// are full on the common keys, few enough for two threads to share the
// work evenly
constexpr int kM2lTaskEntries = 4096;

struct MlfmmOptions {
  int leafSize = kDefaultLeafSize;
  int order = kDefaultChebyshevOrder;  // Chebyshev points per axis
  double theta = kDefaultTheta;        // separation: sqrt(3) (h_T + h_S) <= theta |c_T - c_S|
  // Cost of one tensor evaluation in P2P pairs, for the choice between the
  // far passes and P2P (dual_tree.hpp); tests set it near 0 to send every
  // facing, separated pair through the far field at small N.
  double tensorCost = kTensorCostPerPair;
  // A precomputed M2L entry's cost as a share of the P^2 tensor
  // evaluations of one made on the fly, for the same choice (FarCosts in
  // dual_tree.hpp); 1 on the fly. Set by setM2lMode for per-offset.
  double m2lCostShare = 1.0;
  double mixedTolerance = kDefaultMixedTolerance;  // >= 0; 0: exact refinement
  // The bound w_j on every source's radiosity the budget assumes; 0: from
  // the scene (radiosityBounds in methods/mixed_pairs.hpp). Tests set the
  // largest x they apply.
  double radiosityBound = 0.0;
  // The cap on the mixed pairs' exact checks, in leaf sizes per patch
  // (mixed_pairs.hpp); tests set 0 (every pair decided by its screen) or
  // infinity.
  double mixedCheckLeavesPerPatch = kMixedCheckLeavesPerPatch;
  // Which mixed pairs get the budget first (methods/mixed_order.hpp).
  // Breadth first by default: by work saved per unit of error, scene A at
  // N = 1e5 keeps 5% fewer direct pairs (9% fewer mixed) and a 4.6 times
  // smaller sampled error, B the same pairs, but setup grows by about a
  // second (the survey visits the whole exact refinement; README, "Mixed
  // pairs"). `--mixed-order`; tests compare the two.
  MixedOrder mixedOrder = MixedOrder::BreadthFirst;
  // Node pairs of shapes that cannot face each other dropped before the
  // bounds (methods/zero_by_shape.hpp); tests turn it off to compare.
  bool zeroByShape = true;
  // Issue 11, part 5: every normal class's octree over one bounding cube
  // (boxes/normal_split.hpp), so that M2L offsets repeat across classes
  // (methods/m2l_offsets.hpp; the metrics' m2l_offsets). A different
  // tree, hence a different error: set with the per-offset M2L only
  // (setM2lMode below; the tool's default, defaultMlfmmOptions).
  bool sharedCube = false;
  // Issue 11, part 5 (methods/m2l_per_offset.hpp): M2L entries
  // whose offset key has at least this many entries through one
  // precomputed operator per key (0: every entry on the fly), dense or, with
  // m2lRankTolerance in (0, 1), truncated at that relative tolerance
  // (methods/m2l_low_rank.hpp: a randomised range finder, checked against K).
  // m2lBySymmetry: keys up to the cube's 48 symmetries (fewer operators,
  // each entry relabelled into its key's frame).
  int m2lPerOffsetMinEntries = 0;
  double m2lRankTolerance = 0.0;
  bool m2lBySymmetry = false;
  // Covered entries per task of the per-offset apply's threads
  // (methods/m2l_per_offset.hpp); tests set a few so that small trees
  // have many tasks.
  int m2lTaskEntries = kM2lTaskEntries;
  // A node whose patches share one normal (methods/planar_nodes.hpp) takes
  // its multipole as n (x) m and its local as n . L: P2M and L2P make a
  // third of their products, and per-offset M2L has P rows or columns
  // instead of 3P on its side. Exact to the normals' tolerance; tests turn
  // it off to compare.
  bool planarNodes = true;
  // A planar leaf in one coordinate plane of its cube (methods/flat_leaves.hpp)
  // factors its weights along that axis: P2M and L2P take p^2 weights a
  // row instead of p^3. Exact to the shared coordinate's tolerance; needs
  // planarNodes; tests turn it off to compare.
  bool flatLeaves = true;
  // Each P2P target leaf's source ranges without the chunks of kZeroChunk
  // sources that no row of the leaf faces (methods/zero_chunks.hpp): their
  // pairs are exactly zero, so the sums change by their order only; tests
  // turn it off to compare.
  bool zeroChunks = true;
  // With sourceMoments and flatLeaves: P2P from flat leaves by the in-plane
  // kernel (kernel/p2p_in_plane.hpp), exact to the planar normals'
  // tolerance; tests turn it off to compare.
  bool inPlaneP2p = true;
  // The sources are their triangles' centroids with second moments: every
  // pair takes the moment rule (FarRule::Moment; methods/form_factor_rule.hpp),
  // P2P by pair and the far field by P2M (the interpolation weights'
  // Hessians contracted with M), so no P2L pass (its sources would need
  // the kernel's Hessian): what P2L would take goes to M2L. Set by
  // makeOperator from the form factor. The mixed pairs' budget counts the
  // moment terms too (mixed_pairs.hpp).
  bool sourceMoments = false;
  // How the polygon rule's band is summed under FarRule::Point
  // (methods/band_model.hpp; `--band`): makeOperator reads it and, to carry
  // the band, sets sourceMoments and pointBeyondBand.
  BandModel band = BandModel::Carry;
  // With sourceMoments: the rule's radii when the band is carried, so that
  // P2P leaf pairs farther apart than every source's band edge
  // (NearRadii::bandAt) take Eq. (2), the rule there; band == 0 (FarRule::Moment):
  // every P2P pair takes the moment rule.
  NearRadii pointBeyondBand{};
};

// --visibility-grain block: the segments that screen a node pair above
// the leaves (receivers spread over the target node, each to the first
// source it faces): all free keeps the pair's expansion unrefined, too few
// segments traced or any cut refines it. Unmeasured against other counts
constexpr int kNodeScreenReceivers = 64;

// `--m2l per-offset` (issue 11, part 5), the tool's default
// (defaultMlfmmOptions): the shared cube, keys up to the cube's
// symmetries, operators truncated at `--m2l-tol` for the keys of at least
// kPerOffsetMinEntries entries (the rest on the fly). 1e-5: on B at 1e6
// the same largest error as 1e-7 (4.5e-5) at a third of the operators'
// rank; 1e-4 raised the mean error to 1.3e-5, over issue 11's 1e-5.
constexpr const char* kDefaultM2lMode = "per-offset";
constexpr double kDefaultM2lRankTolerance = 1e-5;
constexpr int kPerOffsetMinEntries = 8;
// Its M2L entry's cost against one made on the fly, for the traversal's
// choice of far pass or P2P: measured on scene B at N = 2e5 (point rule,
// 2 threads, quiet machine), 1.56 us an entry against 7.8 us (M2L stage
// seconds over entries: 0.20; 0.21 on a loaded machine, 3.1 against
// 14.9 us), rounded up, as B's lists are the same for any share up to 0.5. At 1 the shared cube's tree sends more pairs to P2P than each
// class's own cube does, and per-offset gains nothing. One number for every
// tolerance and order, and for the entries of keys too rare for an
// operator (made on the fly): a model, not a measurement per entry.
constexpr double kPerOffsetM2lCostShare = 0.25;
// name: on-the-fly (MlfmmOptions' own M2L: each class's cube, no
// operators) | per-offset; tolerance in (0, 1). InputError naming --m2l or
// --m2l-tol otherwise.
void setM2lMode(MlfmmOptions& options, const std::string& name, double tolerance);

// "per-offset" or "on-the-fly": the M2L mode `options` were set to
const char* m2lModeName(const MlfmmOptions& options);

// What the tool runs by default (solve, run, bench: MethodOptions::mlfmm):
// MlfmmOptions{} with M2L per offset (kDefaultM2lMode at
// kDefaultM2lRankTolerance). MlfmmOptions{} itself makes M2L on the fly,
// the form the tests build on.
MlfmmOptions defaultMlfmmOptions();

// InputError naming the option (--leaf-size, --order, --theta, --mixed-tol) when out of range.
void validate(const MlfmmOptions& options);

// facing: the shapes' proof (visibility/shape_facing.hpp) when the caller
// has it (makeOperator shares one with the near field), else computed here.
std::unique_ptr<GatherOperator> makeMlfmm(const Patches& patches, const MlfmmOptions& options,
                                          Precision precision, const ShapeFacing* facing = nullptr);

}  // namespace radfmm
