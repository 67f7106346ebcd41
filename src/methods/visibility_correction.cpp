#include "methods/visibility_correction.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <functional>
#include <optional>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "methods/block_visibility_correction.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/near_rule.hpp"
#include "methods/visibility_pair_view.hpp"
#include "visibility/pair_visibility.hpp"

namespace radfmm {

namespace {

class VisibilityOperator final : public GatherOperator {
 public:
  VisibilityOperator(std::unique_ptr<GatherOperator> inner, VisibilityCorrection correction,
                     nlohmann::json info)
      : inner_(std::move(inner)), correction_(std::move(correction)), info_(std::move(info)) {}

  std::string name() const override { return inner_->name(); }

  void apply(const RgbField& x, RgbField& y) override {
    inner_->apply(x, y);
    Timer timer;
    // No occluded pair: nothing added, so the result is the inner one bit for bit
    if (correction_.c.nonZeros() > 0) correction_.c.addProduct(x, y);
    stages_ = inner_->lastApplyStages();
    stages_.push_back({"visibility", timer.seconds()});
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  std::size_t setupBytes() const override {
    return inner_->setupBytes() + correction_.c.bytes();
  }

  nlohmann::json parameters() const override {
    nlohmann::json p = inner_->parameters();
    p["visibility"] = info_;
    return p;
  }

 private:
  std::unique_ptr<GatherOperator> inner_;
  VisibilityCorrection correction_;
  nlohmann::json info_;
  std::vector<StageTime> stages_;
};

}  // namespace

VisibilityMode parseVisibilityMode(const std::string& name) {
  if (name == "none") return VisibilityMode::None;
  if (name == "rays") return VisibilityMode::Rays;
  if (name == "auto") return VisibilityMode::Auto;
  throw InputError("--visibility: '" + name + "' is not one of none, rays, auto");
}

const char* visibilityModeName(VisibilityMode mode) {
  switch (mode) {
    case VisibilityMode::None: return "none";
    case VisibilityMode::Rays: return "rays";
    case VisibilityMode::Auto: return "auto";
  }
  return "?";
}

VisibilityGrain parseVisibilityGrain(const std::string& name) {
  if (name == "pair") return VisibilityGrain::Pair;
  if (name == "block") return VisibilityGrain::Block;
  throw InputError("--visibility-grain: '" + name + "' is not one of pair, block");
}

const char* visibilityGrainName(VisibilityGrain grain) {
  return grain == VisibilityGrain::Block ? "block" : "pair";
}

bool methodHasBlockVisibility(const std::string& method) { return method == "mlfmm"; }

void checkVisibilityGrain(VisibilityGrain grain, const std::string& method) {
  if (grain == VisibilityGrain::Block && !methodHasBlockVisibility(method)) {
    throw InputError(fmt::format(
        "--visibility-grain block: --method {} has no blocks to estimate (mlfmm has)", method));
  }
}

FarFieldOcclusionResult FarFieldOcclusion::occludeFarFieldByBlocks(const FarFieldClassifier&) {
  throw InputError("--visibility-grain block: this method has no blocks to estimate (mlfmm has)");
}

nlohmann::json farClassJson(const FarClassCounts& c, double seconds) {
  const auto share = [&](long long k) {
    return c.interactions > 0 ? static_cast<double>(k) / static_cast<double>(c.interactions) : 0.0;
  };
  return {{"interactions", c.interactions},
          {"culled", c.culled},
          {"visible_by_rays", c.visible},
          {"hidden", c.hidden},
          {"hidden_proved", c.provedHidden},
          {"partial", c.partial},
          {"share_visible", share(c.culled + c.visible)},
          {"share_culled", share(c.culled)},
          {"share_hidden", share(c.hidden)},
          {"share_partial", share(c.partial)},
          {"rays", c.rays},
          {"seconds", seconds}};
}

bool methodModelsVisibility(const std::string& method) {
  return method == "direct" || method == "pre-fmm-s" || method == "pre-fmm-r" || method == "slfmm" ||
         method == "mlfmm";
}

void checkVisibilityMethod(VisibilityMode mode, const std::string& method) {
  if (mode == VisibilityMode::Rays && !methodModelsVisibility(method)) {
    throw InputError(fmt::format(
        "--visibility rays: --method {} does not model occlusion (direct, pre-fmm-s, "
        "pre-fmm-r, slfmm and mlfmm do; issue 12)",
        method));
  }
}

namespace {

// The shapes' names, one per shape value (the audit counts shapes by them).
std::vector<std::string> allShapeNames(const Patches& patches, std::vector<std::string> names) {
  int shapes = 0;
  for (int s : patches.shape) shapes = std::max(shapes, s + 1);
  for (int k = static_cast<int>(names.size()); k < shapes; ++k) {
    names.push_back(fmt::format("shape {}", k));
  }
  return names;
}

std::string farSummary(const FarClassCounts& c, const std::string& method, bool blocks) {
  const auto pct = [&](long long k) {
    return c.interactions > 0 ? 100.0 * static_cast<double>(k) / static_cast<double>(c.interactions)
                              : 0.0;
  };
  return fmt::format(
      "far field: {} {} pairs, {:.1f}% visible ({:.1f}% culled, no ray), {:.1f}% hidden "
      "(dropped), {:.1f}% partial ({}), {} rays",
      c.interactions, method == "mlfmm" ? "node" : "box", pct(c.culled + c.visible), pct(c.culled), pct(c.hidden), pct(c.partial),
      method != "mlfmm" ? "pair by pair"
      : blocks          ? "refined into their children, leaf blocks screened and sampled"
                        : "refined into their children, pair by pair at the leaves",
      c.rays);
}

}  // namespace

std::unique_ptr<GatherOperator> withVisibility(std::unique_ptr<GatherOperator> inner,
                                               const std::string& method, const Patches& patches,
                                               const FormFactorOptions& formFactor,
                                               const VisibilityOptions& options,
                                               VisibilityDecision& decision,
                                               const SharedShapeGeometries* shapes) {
  decision = {};
  decision.json = {{"mode", visibilityModeName(options.mode)}, {"samples", options.samples},
                   {"grain", visibilityGrainName(options.grain)}};
  FarFieldOcclusion* far = farFieldOcclusionOf(*inner);
  const bool supported = methodModelsVisibility(method) && (method == "direct" || far);
  if (options.mode == VisibilityMode::None) {
    decision.why = "none: occlusion ignored (--visibility auto or rays models it)";
    decision.json["decision"] = "none";
    decision.json["why"] = decision.why;
    return inner;
  }
  checkVisibilityMethod(options.mode, method);
  checkVisibilityGrain(options.grain, method);
  const std::vector<std::string> names = allShapeNames(patches, options.shapeNames);
  std::optional<OcclusionAudit> audit;
  // The fast methods' culling needs the audit's proofs under rays too
  if (options.mode == VisibilityMode::Auto || far) {
    if (shapes) shapes->requireFor(patches);
    const SharedShapeGeometries own(patches);
    const SharedShapeGeometries& geometries = shapes ? *shapes : own;
    audit = auditOcclusion(geometries, names);
    // seconds: the audit's own, with the geometries only if it made them
    // (under mlfmm and the polygon rule the zero pairs did, before)
    nlohmann::json a = {{"shape_pairs_proved", audit->pairsProved},
                        {"shape_pairs_needing_rays", audit->pairsNeeding},
                        {"reasons", audit->reasons},
                        {"occluders", audit->occluders},
                        {"seconds", audit->seconds},
                        {"shape_geometry_seconds", geometries.seconds()}};
    decision.json["audit"] = a;
  }
  if (options.mode == VisibilityMode::Auto) {
    if (!audit->anyNeedsRays()) {
      decision.why = fmt::format(
          "auto: none, proved for all {} shape pairs that no occluder can cut a segment between "
          "facing patches",
          audit->pairsProved);
      decision.json["decision"] = "none";
      decision.json["why"] = decision.why;
      return inner;
    }
    if (!supported) {
      decision.why = fmt::format(
          "auto: {} of {} shape pairs may be occluded (by '{}'), but --method {} has no "
          "visibility yet: occlusion IGNORED",
          audit->pairsNeeding, audit->pairsNeeding + audit->pairsProved,
          fmt::join(audit->occluders, "', '"), method);
      decision.json["decision"] = "none";
      decision.json["why"] = decision.why;
      return inner;
    }
  }
  if (!supported) {  // rays, a method that passed the name check without a far-field seam
    throw InputError(fmt::format("--visibility rays: --method {} has no far-field visibility",
                                 method));
  }
  VisibilityCorrection c;
  if (far) {
    // The far field classified once, then per-pair V where the method sums pair by pair
    const OcclusionScene scene(patches);
    const PatchGroups groups = far->groupsForVisibility();
    // Hidden box pairs proved with the per-pair rule's own segments (exact)
    const PairVisibility exact(patches, scene, options.samples);
    const PatchView view{patches, triangleSizes(patches)};
    // The pairs the polygon rule's near field corrects (exact or band terms,
    // closer than bandAt(size of j) sizes of j, in the kernel frame as
    // direct.cpp's bandRows decides it); the point rule has none
    const double scale = kernelFrame(patches).scale;
    std::function<bool(Index, Index)> nearTerms;
    double nearReach = 0.0;  // kernel frame: no pair farther apart has near terms
    if (formFactor.rule == FormFactorRule::Polygon) {
      const NearRule rule(formFactor);
      nearTerms = [&view, scale, rule](Index i, Index j) {
        // 1% wider: the vectorised band decides membership in float
        const double reach = 1.01 * rule.reach(view.size(j) / scale) * scale;
        return (view.p.centre.row(j) - view.p.centre.row(i)).squaredNorm() < reach * reach;
      };
      for (Index j = 0; j < patches.size(); ++j) {
        nearReach = std::max(nearReach, 1.01 * rule.reach(view.size(j) / scale));
      }
    }
    const FarFieldClassifier classifier(
        patches, scene, *audit, groups.ids, groups.begin, &exact,
        [&](Index i, Index j) { return mayExchange(view, formFactor.rule, i, j); }, nearTerms,
        nearReach);
    const bool blocks = options.grain == VisibilityGrain::Block;
    FarFieldOcclusionResult r =
        blocks ? far->occludeFarFieldByBlocks(classifier) : far->occludeFarField(classifier);
    if (blocks) {  // the blocks' rays are in the far field's count
      Timer timer;
      SampledBlockCorrection sampled =
          sampleBlockCorrection(patches, classifier, r.sampledBlocks, options.samples, options.memoryBytes);
      c.c = std::move(sampled.c);
      c.seconds = timer.seconds();
      c.rays = sampled.rays;
      decision.json["blocks"] = {{"screened", r.blocksScreened},
                                 {"hidden", r.blocksHidden},
                                 {"visible", r.blocksVisible},
                                 {"sampled", static_cast<long long>(r.sampledBlocks.size())},
                                 {"receiver_draws", sampled.draws},
                                 {"sample_rays", sampled.rays}};
    } else {
      const BlockPairSource source{&classifier, &r.direct};
      c = makeVisibilityCorrection(patches, formFactor, options.samples, &*audit, &source,
                                   options.memoryBytes);
    }
    decision.json["far_field"] = farClassJson(r.far, r.seconds);
    if (!blocks) {  // the blocks' own counts are in "blocks"
      decision.json["near_group_pairs"] = c.blockPairs;
      decision.json["near_group_pairs_culled"] = c.blockPairsCulled;
      decision.json["near_rays"] = c.rays;  // "rays" below: near and far
    }
    decision.json["far_field"]["summary"] = farSummary(r.far, method, blocks);
    c.rays += r.far.rays;
    c.seconds += r.seconds;
  } else {
    c = makeVisibilityCorrection(patches, formFactor, options.samples,
                                 options.mode == VisibilityMode::Auto ? &*audit : nullptr,
                                 nullptr, options.memoryBytes);
  }
  decision.rays = true;
  decision.why =
      options.mode == VisibilityMode::Auto
          ? fmt::format("auto: rays for {} of {} shape pairs (may occlude: '{}'; e.g. {})",
                        audit->pairsNeeding, audit->pairsNeeding + audit->pairsProved,
                        fmt::join(audit->occluders, "', '"), audit->reasons.front())
          : std::string(far ? "--visibility rays: rays for the facing pairs the audit cannot clear"
                            : "--visibility rays: rays for every facing pair");
  decision.json["decision"] = "rays";
  decision.json["why"] = decision.why;
  decision.json["rays"] = c.rays;
  decision.json["pairs_tested"] = c.pairsTested;
  decision.json["pairs_partial"] = c.pairsPartial;
  decision.json["pairs_hidden"] = c.pairsHidden;
  decision.json["stored_entries"] = c.c.nonZeros();
  nlohmann::json by = nlohmann::json::array();
  for (int s = 0; s < c.shapes; ++s) {
    for (int t = s; t < c.shapes; ++t) {
      const long long count = c.occludedByShapes[static_cast<std::size_t>(s * c.shapes + t)];
      const auto name = [&](int k) {
        return k < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(k)]
                                                  : fmt::format("shape {}", k);
      };
      if (count > 0) by.push_back({{"shapes", {name(s), name(t)}}, {"occluded_pairs", count}});
    }
  }
  decision.json["occluded_by_shape_pair"] = by;
  decision.json["seconds"] = c.seconds;
  return std::make_unique<VisibilityOperator>(std::move(inner), std::move(c), decision.json);
}

}  // namespace radfmm
