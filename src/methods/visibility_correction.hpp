#pragma once
// Visibility as a correction on top of a method (issue 12, parts 3 and 5;
// method.md, section 5): with occlusion F_ij becomes F_ij V_ij, so
//
//   F_vis x = F x + C x,   C_ij = -(1 - V_ij) F_ij,
//
// stored only for the pairs with V_ij < 1 (a sparse matrix built in setup:
// rays do not depend on the radiosities). The method's vectorised pair loop
// is untouched and the correction is one more term, as the exact near field
// is (methods/near_field_correction.hpp). F_ij in C is the rule the run
// uses pair by pair: Eq. (2) with --form-factor point; with polygon the
// exact, quadrature or point rule the operator composes for that pair
// (methods/near_rule.hpp), so a hidden pair's F_ij V_ij is 0 up to
// rounding.
//
// --visibility none | rays | auto (default none for now: issue 12 asks for
// auto, but auto finds occlusion in scene B (its light hangs 0.8 mm under
// the ceiling, its left wall is not planar), so under auto every direct
// solve of B would cast O(N^2 k) rays and differ from the box methods, which
// ignore occlusion: the experiments' references would change under them):
//   none  ignore occlusion (the seed's model);
//   rays  V for every facing pair (k rays each, --visibility-samples);
//   auto  visibility/occlusion_audit first proves, shape pair by shape pair,
//         where no occluder can cut a segment between facing patches; rays
//         only for the pairs it cannot prove, none if it proves every pair.
// The direct method casts rays for its pairs; the single-level box methods
// (pre-fmm-s, pre-fmm-r, slfmm) classify their far box pairs first
// (methods/far_field_occlusion.hpp, visibility/far_field_classifier.hpp:
// culling, then rays; hidden pairs dropped, partial ones summed pair by
// pair) and cast per-pair rays only in their near field and refined pairs.
// They always use the audit's proofs for the culling, also under rays.
// mlfmm classifies its far node pairs the same way and refines the
// partial ones into their children's pairs (methods/occluded_lists.hpp),
// with per-pair rays only at the leaves and in its P2P lists; or, with
// --visibility-grain block, with screened blocks and rays sampled per
// receiver and leaf block (methods/block_visibility_correction.hpp).

#include <memory>
#include <string>
#include <vector>

#include <cstdint>
#include <nlohmann/json.hpp>

#include "methods/visibility_correction_rows.hpp"
#include "methods/far_field_occlusion.hpp"
#include "methods/form_factor_rule.hpp"
#include "methods/gather_operator.hpp"
#include "scene/patches.hpp"
#include "visibility/occlusion_audit.hpp"
#include "visibility/shared_shape_geometries.hpp"

namespace radfmm {

enum class VisibilityMode { None, Rays, Auto };

VisibilityMode parseVisibilityMode(const std::string& name);  // InputError naming --visibility
const char* visibilityModeName(VisibilityMode mode);

// --visibility-grain: pair, V_ij per patch pair (k rays each, method.md);
// block, mlfmm only: its blocks screened, and the partly visible ones
// sampled with up to k rays per receiver and source leaf
// (methods/block_visibility_correction.hpp): not exact, far fewer rays.
enum class VisibilityGrain { Pair, Block };

VisibilityGrain parseVisibilityGrain(const std::string& name);  // InputError naming --visibility-grain
const char* visibilityGrainName(VisibilityGrain grain);
// InputError naming --visibility-grain when `method` (CLI name) has no
// block grain (methodHasBlockVisibility).
void checkVisibilityGrain(VisibilityGrain grain, const std::string& method);

// The default memory budget of the stored V values, as a share of the
// machine's memory (the solve needs the rest).
inline constexpr double kVisibilityMemoryShare = 0.5;

struct VisibilityOptions {
  VisibilityMode mode = VisibilityMode::Auto;
  VisibilityGrain grain = VisibilityGrain::Pair;
  int samples = 1;                      // k per pair (under VisibilityGrain::Block: a receiver's brightest leaf block's); checkVisibilitySamples
  std::vector<std::string> shapeNames;  // index = Patches::shape, for the audit's reasons
  // Bytes the stored correction may take (--visibility-memory); 0: the
  // kVisibilityMemoryShare of the machine's memory. Beyond it the setup
  // stops with an InputError naming the option.
  double memoryBytes = 0.0;
};

struct VisibilityCorrection {
  CorrectionRows c;  // N by N
  long long rays = 0;         // segments traced
  long long pairsTested = 0;  // unordered facing pairs given rays
  long long pairsPartial = 0; // 0 < V < 1
  long long pairsHidden = 0;  // V = 0
  long long blockPairs = 0;   // group pairs summed pair by pair (fast methods; 0 for direct)
  long long blockPairsCulled = 0;  // of those, proved free of occlusion: no ray
  int shapes = 0;
  std::vector<long long> occludedByShapes;  // #shapes^2, [s * shapes + t] for s <= t: pairs with V < 1
  double seconds = 0.0;
};

// Where a fast method's pairs come from: the patch pairs of `blocks`
// (its near field and refined far field), over the classifier's groups;
// the group pairs the classifier culls need no ray.
struct BlockPairSource {
  const FarFieldClassifier* classifier = nullptr;
  const PairBlocks* blocks = nullptr;
};

// The bytes C takes per occluded pair while built and kept (two entries of
// column and value, the rays' record, the entries' k-counts).
inline constexpr double kCorrectionBytesPerPair = 2 * (4 + 8 + 1) + 8;

// C over the facing pairs whose shapes `audit` says need rays (every pair
// when audit is null), k = samples rays per pair; only the pairs of
// `source` when given. Throws InputError naming --visibility-memory as soon
// as the occluded pairs found would take more than memoryBytes.
VisibilityCorrection makeVisibilityCorrection(const Patches& patches,
                                              const FormFactorOptions& formFactor, int samples,
                                              const OcclusionAudit* audit,
                                              const BlockPairSource* source = nullptr,
                                              double memoryBytes = 0.0);

// Rows `rows` of C x as the direct method with this visibility has them
// (the reference of a sampled error at N too large for a direct solve
// with rays): V by `samples` rays for every pair (i in rows, j) that may
// exchange, whose shapes `audit` says need rays (every pair when audit is
// null, as --visibility rays). #rows by 3.
RgbField correctionAtRows(const Patches& patches, const FormFactorOptions& formFactor, int samples,
                          const OcclusionAudit* audit, const std::vector<Index>& rows,
                          const RgbField& x);

// Whether `method` (its CLI name) models visibility: direct, the box methods and mlfmm.
bool methodModelsVisibility(const std::string& method);

// InputError naming --visibility when `method` cannot take `mode` (rays:
// methodModelsVisibility). withVisibility checks it too; callers check it
// first to fail before any work.
void checkVisibilityMethod(VisibilityMode mode, const std::string& method);

// What a run decided and why, for the first lines of `solve` and the metrics.
struct VisibilityDecision {
  bool rays = false;
  std::string why;       // one line
  nlohmann::json json;   // mode, decision, why, audit, rays, pairs, seconds
};

// `inner` with visibility as `options` and the method allow; decision is
// filled in. method: the CLI name. A fast method's far field is classified
// through farFieldOcclusionOf(*inner) (its lists change). shapes: the
// solve's shape geometries when the caller shares them with makeOperator's
// zero pairs, else made here for the audit.
std::unique_ptr<GatherOperator> withVisibility(std::unique_ptr<GatherOperator> inner,
                                               const std::string& method, const Patches& patches,
                                               const FormFactorOptions& formFactor,
                                               const VisibilityOptions& options,
                                               VisibilityDecision& decision,
                                               const SharedShapeGeometries* shapes = nullptr);

}  // namespace radfmm
