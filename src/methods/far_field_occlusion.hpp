#pragma once
// The seam between a fast method's lists and visibility (issue 12, part 4;
// method.md, section 5). A method that can model occlusion in its far field
// derives from FarFieldOcclusion besides GatherOperator (wrappers such as
// the exact near field derive from OperatorWrapper, so that
// farFieldOcclusionOf finds it through them). methods/visibility_correction
// then:
//
//  1. hands the method a FarFieldClassifier over the method's own groups
//     (groupsForVisibility: boxes, tree nodes);
//  2. the method classifies each of its far interactions once (culling,
//     then rays), drops the hidden ones from its lists, and sums the partial
//     ones pair by pair (refining them first where it has children: mlfmm's
//     V/W/X entries); it returns the group pairs it now sums pair by pair;
//  3. visibility_correction adds -(1 - V_ij) F_ij over the patch pairs of
//     those group pairs (the near field and the refined far field), as for
//     the direct method.
//
// The single-level box methods (methods/box_methods) implement it, and
// mlfmm (methods/mlfmm, methods/occluded_lists), whose partial far entries
// are refined into their children's before falling back to P2P at the
// leaves.

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.hpp"
#include "methods/gather_operator.hpp"
#include "visibility/far_field_classifier.hpp"

namespace radfmm {

// Patch groups as a method's lists see them: group g is the patch ids
// ids[begin[g] .. begin[g+1]). They may nest (mlfmm's tree nodes); the
// groups that PairBlocks name must be disjoint (boxes, leaves).
struct PatchGroups {
  std::vector<Index> ids;
  std::vector<Index> begin;
};

// What a method sums pair by pair after the far field is classified:
// unordered group pairs (a <= b), each listed once, where the method's
// lists are symmetric (the box methods); or, `directed`, ordered pairs
// (target group, source group): receivers of the first gather the
// second's patches pair by pair, and the correction scales only those
// (mlfmm, whose mixed-pair budget is per receiver, so that (a, b) may be
// summed pair by pair while (b, a) is not).
struct PairBlocks {
  std::vector<std::pair<int, int>> pairs;
  bool directed = false;
};

struct FarFieldOcclusionResult {
  PairBlocks direct;     // the near field plus the refined (partial) far pairs
  FarClassCounts far;    // the far interactions' classes and rays
  double seconds = 0.0;  // the classification's setup time
  // --visibility-grain block (direct.pairs then empty): the blocks the
  // method sums pair by pair that its screen found partly visible,
  // directed (target group, source group: receivers of the first gather
  // the second), to be sampled receiver by receiver; and the blocks
  // screened, dropped as hidden and kept whole as visible
  std::vector<std::pair<int, int>> sampledBlocks;
  long long blocksScreened = 0, blocksHidden = 0, blocksVisible = 0;
};

class FarFieldOcclusion {
 public:
  virtual ~FarFieldOcclusion() = default;
  // The groups the method's interactions join, in the method's group ids.
  virtual PatchGroups groupsForVisibility() const = 0;
  // Classifies every far interaction once (classifier's groups are those of
  // groupsForVisibility), drops the hidden, refines the partial. Called at
  // most once, in setup, before the first apply.
  virtual FarFieldOcclusionResult occludeFarField(const FarFieldClassifier& classifier) = 0;
  // The same where occludeFarField would give per-pair V, with the block
  // grain (--visibility-grain block): the classification by the proofs,
  // then by the classifier's screenBlock (visible pairs keep their
  // expansion), partial pairs refined to the method's smallest groups,
  // whose blocks are screened in turn; the partly visible ones come back
  // in sampledBlocks. Methods without it say so.
  virtual FarFieldOcclusionResult occludeFarFieldByBlocks(const FarFieldClassifier& classifier);
};

// Whether the method (CLI name) implements occludeFarFieldByBlocks.
bool methodHasBlockVisibility(const std::string& method);

// An operator that wraps another and adds to its result (the exact near
// field) shows the inner one.
class OperatorWrapper {
 public:
  virtual ~OperatorWrapper() = default;
  virtual GatherOperator& wrapped() = 0;
};

// op's far field as visibility can classify it, through wrappers; null
// where the method has none to occlude (direct).
inline FarFieldOcclusion* farFieldOcclusionOf(GatherOperator& op) {
  if (auto* far = dynamic_cast<FarFieldOcclusion*>(&op)) return far;
  if (auto* w = dynamic_cast<OperatorWrapper*>(&op)) return farFieldOcclusionOf(w->wrapped());
  return nullptr;
}

// The counts as the metrics give them: each class's share of the far
// interactions and the rays cast.
nlohmann::json farClassJson(const FarClassCounts& c, double seconds);

}  // namespace radfmm
