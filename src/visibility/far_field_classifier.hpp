#pragma once
// Visibility between two groups of patches (boxes, tree nodes) for the far
// field of a fast method (issue 12, part 4; method.md, section 5): every
// far interaction is classified once in setup as
//
//   visible  every segment between the groups is free: keep the expansion;
//   hidden   every segment is cut: drop the interaction;
//   partial  some are cut: refine (per-pair V at the leaves).
//
// First by culling, a proof: the segments between the groups lie in the
// hull of their bounding spheres, inside the capsule around the centres'
// segment with the larger radius. Only the shapes that the occlusion audit
// could not clear for the groups' shape pairs (OcclusionAudit::cutters) may
// cut them, and a planar shape of one group whose plane the other group
// straddles (the audit's proof covers facing points only); if no triangle of those shapes reaches into the capsule (a
// tree of the triangles' bounding spheres, per shape), the pair is
// visible with no ray. Otherwise by rays, which sample and prove nothing:
// up to kGroupSamples patches of each group (the extreme centroids along
// eight diagonal directions, and the one nearest the mean), one
// centroid-to-centroid segment per facing sample pair: all cut is hidden,
// anything else partial. Before the rays, a proof of the opposite kind:
// hidden with no ray where one shape that may cut is a convex planar
// polygon that every segment between the groups crosses inside, kept off
// its edges, or a convex solid of such shapes encloses one group
// (provedHidden). Rays never call a pair visible (under the per-pair
// grain; the block grain's screens do, screenBlock): a pair whose
// samples all see each other may still have a few segments cut (a block's
// edge between them), and keeping its expansion then errs by up to the
// occluded F (measured 4.9e-2 on scene C, N = 2,034).

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "scene/patches.hpp"
#include "visibility/occlusion_audit.hpp"
#include "visibility/occlusion_scene.hpp"
#include "visibility/pair_visibility.hpp"

namespace radfmm {

enum class FarClass : std::uint8_t { Visible, Hidden, Partial };

// Sample patches per group for the classifying rays: at most 9 x 9 rays
// per pair (a wall's flat box has about 5 distinct extremes: its corners
// and its middle, so about 25).
inline constexpr int kGroupSamples = 9;

// Tallies of a classification, added up over threads.
struct FarClassCounts {
  long long interactions = 0;  // pairs of groups classified
  long long culled = 0;        // visible by culling, no ray
  long long visible = 0;       // visible by rays (culled not included)
  long long hidden = 0;        // by the proof or by every per-pair segment cut
  long long provedHidden = 0;  // of hidden: by the proof, no ray
  long long partial = 0;
  long long rays = 0;
  FarClassCounts& operator+=(const FarClassCounts& o);
};

class FarFieldClassifier {
 public:
  // groups: patch ids of each group, group g = ids[begin[g] .. begin[g+1]);
  // the groups need not cover every patch. scene and audit must outlive the
  // classifier.
  //
  // A pair is hidden (dropped) only when that is exact: every pair of its
  // patches that `mayExchange` (the form factor can be positive in either
  // direction) has all k segments of `visibility` cut, so the per-pair rule
  // would give V = 0 throughout, and no pair is one that `nearTerms` says
  // the operator's near field corrects (the exact and band terms of the
  // polygon rule are added whatever the box lists hold, so dropping such a
  // pair from the lists would leave those terms). Without `visibility`
  // nothing is hidden. nearReach: the kernel-frame distance beyond which
  // `nearTerms` holds for no pair (the proofs of provedHidden do not
  // visit pairs, so it holds only for groups farther apart than that).
  FarFieldClassifier(const Patches& patches, const OcclusionScene& scene,
                     const OcclusionAudit& audit, std::vector<Index> ids,
                     std::vector<Index> begin, const PairVisibility* visibility = nullptr,
                     std::function<bool(Index, Index)> mayExchange = {},
                     std::function<bool(Index, Index)> nearTerms = {},
                     double nearReach = std::numeric_limits<double>::infinity());
  ~FarFieldClassifier();
  FarFieldClassifier(const FarFieldClassifier&) = delete;
  FarFieldClassifier& operator=(const FarFieldClassifier&) = delete;

  int groups() const { return static_cast<int>(begin_.size()) - 1; }
  const OcclusionScene& scene() const { return scene_; }
  std::span<const Index> group(int g) const;

  // Proof that no segment between groups a and b (a == b allowed) can be
  // cut: no triangle of a shape that may cut meets both their capsule and
  // the hull of their boxes (box_pair_hull.hpp) with its plane crossed by
  // segments between them, where the crossings fall on the triangle, off
  // the tracer's untraced ends (far_field_detail.hpp, crossingClear;
  // plane_crossings.hpp); a cutter that is a shape of one group is looked
  // at patch by patch (far_field_own_shape.cpp).
  bool culled(int a, int b) const;
  // Proof that every segment between groups a and b is cut, with no ray
  // (false where none is found): by one shape, a planar shape whose
  // triangles tile a convex polygon, with the two groups' vertex boxes
  // strictly on opposite sides of its plane, and every segment between
  // the boxes' 64 corner pairs crossing the plane inside the polygon, a
  // margin from its edges and from the segments' untraced ends (the
  // crossings of all segments between the boxes lie in the convex hull of
  // those 64: for a fixed end, the crossing is a central projection of the
  // other end, which keeps convex combinations convex); or by a convex
  // solid of such shapes around one group (enclosed, in
  // far_field_hidden_proofs.cpp). Never for groups closer than nearReach
  // when `nearTerms` is given, nor for a shape pair the audit clears (V = 1
  // in the per-pair rule).
  bool provedHidden(int a, int b) const;

  // culled, else the rays' verdict. Thread-safe; counts are added to.
  // exactPairsCap >= 0: a pair of more patch pairs than that is not given
  // the exact hidden check (its per-pair rays) but called partial, for a
  // method that refines partial pairs into smaller ones (mlfmm's tree):
  // the check then runs where it costs no more than the per-pair rays the
  // refined pairs would need anyway, and a failed check wastes little.
  FarClass classify(int a, int b, FarClassCounts& counts, long long exactPairsCap = -1) const;

  // --visibility-grain block (visibility/block_visibility.cpp): whether
  // the block of group a's receivers gathering group b is visible, hidden
  // or partly visible, by a few segments per receiver of a (rays added to
  // counts); receivers > 0: at most that many of a's receivers, spread
  // evenly over its order, each to a source it faces (not weighted),
  // never hidden, and partly visible when it finds fewer than a quarter
  // of them a source to trace to (for node pairs above the leaves). A screen, not a proof: visible or
  // hidden only where every receiver's segment agrees, never hidden where
  // the block has flux no ray may remove (cleared shape pairs, near-field
  // terms).
  FarClass screenBlock(int a, int b, FarClassCounts& counts, int receivers = 0) const;
  // The occluded flux receiver i gathers from patches `sources`, sampled:
  // k segments (the PairVisibility's k) to sources drawn with probability
  // F_ij / F, F = sum_j F_ij over the sources whose shape pair with i
  // needs rays (point rule, world frame), each along one of its pair's k
  // segments (the index hashed).
  // For every cut segment, appends (j, -F / k) to `out`: then
  // sum over out of value * x_j estimates -sum_j (1 - V_ij) F_ij x_j
  // whatever x, unbiased over the draws' rotation (a hash of i and b;
  // duplicates of j may be appended).
  // draws > 0: that many draws in place of k.
  void sampledOcclusion(Index i, std::span<const Index> sources,
                        std::vector<std::pair<Index, double>>& out, FarClassCounts& counts,
                        int draws = 0) const;
  // sum_j F_ij weight_j over the sources whose shape pair with i needs
  // rays (point rule): what a receiver's draws in a block can remove.
  double occludableFlux(Index i, std::span<const Index> sources, std::span<const double> weight) const;

 private:
  struct Group;
  struct SphereTree;
  struct Plane {
    bool planar = false;
    Vec3 normal = Vec3::Zero();
    double offset = 0.0;
    // A planar shape whose triangles tile their convex hull: the hull in
    // the plane's coordinates (u, v), counter-clockwise
    bool convex = false;
    Vec3 u = Vec3::Zero(), v = Vec3::Zero();
    std::vector<std::array<double, 2>> hull;
    double size = 0.0;  // the hull's diameter bound, for the margin
  };
  std::vector<int> cuttersOf(int a, int b) const;
  void convexPolygons();
  bool hiddenByOneShape(int a, int b, const std::vector<int>& cutters) const;
  bool enclosed(int g, int other, const std::vector<int>& cutters) const;
  bool ownShapeClear(int g, int other, int s) const;
  bool straddles(int g, int s) const;
  bool inFrontOfFaces(int g, int other, int s) const;

  const Patches& patches_;
  const PairVisibility* visibility_;
  std::function<bool(Index, Index)> mayExchange_;
  std::function<bool(Index, Index)> nearTerms_;
  double nearReach_;
  const OcclusionScene& scene_;
  const OcclusionAudit& audit_;
  std::vector<Index> ids_, begin_;
  std::vector<Group> groupData_;
  std::vector<SphereTree> shapeTrees_;  // per shape, over its triangles (kernel frame)
  std::vector<Plane> planes_;           // per shape
};

}  // namespace radfmm
