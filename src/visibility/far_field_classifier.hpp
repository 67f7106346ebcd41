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
// anything else partial. Rays never call a pair visible: a pair whose
// samples all see each other may still have a few segments cut (a block's
// edge between them), and keeping its expansion then errs by up to the
// occluded F (measured 4.9e-2 on scene C, N = 2,034).

#include <cstdint>
#include <functional>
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
  long long hidden = 0;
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
  // nothing is hidden.
  FarFieldClassifier(const Patches& patches, const OcclusionScene& scene,
                     const OcclusionAudit& audit, std::vector<Index> ids,
                     std::vector<Index> begin, const PairVisibility* visibility = nullptr,
                     std::function<bool(Index, Index)> mayExchange = {},
                     std::function<bool(Index, Index)> nearTerms = {});
  ~FarFieldClassifier();
  FarFieldClassifier(const FarFieldClassifier&) = delete;
  FarFieldClassifier& operator=(const FarFieldClassifier&) = delete;

  int groups() const { return static_cast<int>(begin_.size()) - 1; }
  const OcclusionScene& scene() const { return scene_; }
  std::span<const Index> group(int g) const;

  // Proof that no segment between groups a and b (a == b allowed) can be
  // cut: no triangle of a shape that may cut reaches into their capsule.
  bool culled(int a, int b) const;
  // culled, else the rays' verdict. Thread-safe; counts are added to.
  FarClass classify(int a, int b, FarClassCounts& counts) const;

 private:
  struct Group;
  struct SphereTree;
  struct Plane {
    bool planar = false;
    Vec3 normal = Vec3::Zero();
    double offset = 0.0;
  };
  std::vector<int> cuttersOf(int a, int b) const;
  bool straddles(int g, int s) const;

  const Patches& patches_;
  const PairVisibility* visibility_;
  std::function<bool(Index, Index)> mayExchange_;
  std::function<bool(Index, Index)> nearTerms_;
  const OcclusionScene& scene_;
  const OcclusionAudit& audit_;
  std::vector<Index> ids_, begin_;
  std::vector<Group> groupData_;
  std::vector<SphereTree> shapeTrees_;  // per shape, over its triangles (kernel frame)
  std::vector<Plane> planes_;           // per shape
};

}  // namespace radfmm
