#include "methods/mlfmm.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <numbers>
#include <optional>
#include <stdexcept>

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
#include "methods/morton_partition.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/occluded_lists.hpp"
#include "methods/planar_nodes.hpp"
#include "methods/zero_by_shape.hpp"
#include "methods/zero_chunks.hpp"
#include "surfaces/surface.hpp"

namespace radfmm {

void validate(const MlfmmOptions& o) {
  if (o.leafSize < 1) throw InputError(fmt::format("--leaf-size {}: must be an integer >= 1", o.leafSize));
  if (o.order < 1 || o.order > kMaxChebyshevOrder) {
    throw InputError(fmt::format("--order {}: must be an integer in [1, {}]", o.order, kMaxChebyshevOrder));
  }
  if (!(o.tensorCost > 0.0)) throw InputError("mlfmm tensor cost must be > 0");
  if (!(o.m2lCostShare > 0.0 && o.m2lCostShare <= 1.0)) throw InputError("mlfmm M2L cost share must be in (0, 1]");
  if (!(o.theta > 0.0 && o.theta < 1.0)) {
    throw InputError(fmt::format("--theta {}: must be in (0, 1)", o.theta));
  }
  if (!(o.mixedTolerance >= 0.0 && o.mixedTolerance < 1.0)) {
    throw InputError(fmt::format("--mixed-tol {}: must be in [0, 1)", o.mixedTolerance));
  }
  if (!(o.radiosityBound >= 0.0)) throw InputError("mlfmm radiosity bound must be >= 0");
  if (o.m2lTaskEntries < 1) throw InputError("mlfmm per-offset M2L: task entries must be >= 1");
  if (o.m2lPerOffsetMinEntries < 0) throw InputError("mlfmm per-offset M2L: minimum entries must be >= 0");
  // Over each class's own cube, entries share a key only when their offsets
  // agree to the key's rounding, not exactly: the per-offset operators are
  // exact on the shared cube's lattice alone
  if (o.m2lPerOffsetMinEntries > 0 && !o.sharedCube) {
    throw InputError("mlfmm per-offset M2L needs the shared cube (MlfmmOptions::sharedCube)");
  }
  if (!(o.m2lRankTolerance >= 0.0 && o.m2lRankTolerance < 1.0)) {
    throw InputError("mlfmm per-offset M2L: rank tolerance must be in [0, 1)");
  }
  if (!(o.mixedCheckLeavesPerPatch >= 0.0)) throw InputError("mlfmm mixed check cap must be >= 0");
}

void setM2lMode(MlfmmOptions& o, const std::string& name, double tolerance) {
  if (name != "on-the-fly" && name != "per-offset") {
    throw InputError("--m2l: '" + name + "' is not one of on-the-fly, per-offset");
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) throw InputError(fmt::format("--m2l-tol {}: must be in (0, 1)", tolerance));
  const MlfmmOptions plain;
  const bool perOffset = name == "per-offset";
  o.sharedCube = perOffset || plain.sharedCube;
  o.m2lBySymmetry = perOffset || plain.m2lBySymmetry;
  o.m2lPerOffsetMinEntries = perOffset ? kPerOffsetMinEntries : plain.m2lPerOffsetMinEntries;
  o.m2lRankTolerance = perOffset ? tolerance : plain.m2lRankTolerance;
  o.m2lCostShare = perOffset ? kPerOffsetM2lCostShare : plain.m2lCostShare;
}

const char* m2lModeName(const MlfmmOptions& o) { return o.m2lPerOffsetMinEntries > 0 ? "per-offset" : "on-the-fly"; }

MlfmmOptions defaultMlfmmOptions() {
  MlfmmOptions o;
  setM2lMode(o, kDefaultM2lMode, kDefaultM2lRankTolerance);
  return o;
}

namespace {

size_t at(int i) { return static_cast<size_t>(i); }

template <typename Real>
class MlfmmOperator final : public GatherOperator, public FarFieldOcclusion {
 public:
  MlfmmOperator(const Patches& patches, const MlfmmOptions& options, const ShapeFacing* facing)
      : options_((validate(options), options)), basis_(options.order), points_(basis_.points()) {
    // Each setup stage timed by name (parameters' setup_stages)
    Timer timer, stage;
    const KernelFrame frame = kernelFrame(patches);
    const Index n = patches.size();
    Vec3Field centres(n, 3);
    for (Index i = 0; i < n; ++i) centres.row(i) = frame.fromWorld(patches.centre.row(i).transpose()).transpose();
    split_ = normalSplitTree(centres, patches.normal, options_.leafSize, options_.sharedCube);
    setupLap("tree", stage);
    const BoxTree& t = split_.tree;
    boxes_ = nodeBoxes(t, centres, patches.normal);
    const NodeBoxes& boxes = boxes_;
    setupLap("node-boxes", stage);
    if (options_.mixedTolerance > 0.0) {
      const double leaf = options_.leafSize;
      budget_ = std::make_unique<MixedPairBudget>(t, boxes, rowPatches(patches, frame, centres), rowBounds(patches),
                                                  options_.mixedTolerance, kMixedCheckLeafPairs * leaf * leaf,
                                                  options_.mixedCheckLeavesPerPatch * leaf * static_cast<double>(n));
    }
    setupLap("mixed-budget", stage);
    if (options_.zeroByShape) {
      byShape_ = std::make_unique<ZeroByShape>(zeroByShape(t, patches, facing ? *facing : shapeFacing(patches)));
    }
    setupLap("zero-by-shape", stage);
    // Source moments: each row's size (the moment term's ramp) and each
    // node's least far gap (FarCosts::minFarGap)
    if (options_.sourceMoments) {
      const Eigen::VectorXd size = triangleSizes(patches) / frame.scale;
      rowSize_.resize(static_cast<size_t>(n));
      for (Index r = 0; r < n; ++r) rowSize_[static_cast<size_t>(r)] = size(t.order[static_cast<size_t>(r)]);
      minFarGap_ = nodeMaxima(t, rowSize_);
      for (double& g : minFarGap_) g *= kMomentRampOuter;
    }
    lists_ = dualTreeLists(split_, boxes, options_.theta, points_, farCosts(), budget_.get(),
                           byShape_.get(), options_.mixedOrder);
    if (budget_) budget_->release();
    setupLap("traversal", stage);

    // Patches in tree row order, as the pair loops read them
    Surface s;
    s.centre.resize(n, 3);
    s.normal.resize(n, 3);
    s.area.resize(n);
    for (Index r = 0; r < n; ++r) {
      const Index id = t.order[static_cast<size_t>(r)];
      s.centre.row(r) = centres.row(id);
      s.normal.row(r) = patches.normal.row(id);
      s.area(r) = frame.areaFromWorld(patches.area(id));
    }
    cloud_ = toPointCloud<Real>(s);
    if (options_.sourceMoments) {
      setSecondMoments(cloud_, patches, frame, t.order);
      setMomentRamp(cloud_, rowSize_);
    }
    if (options_.sourceMoments && options_.pointBeyondBand.band > 0.0) carryBand();
    if (options_.planarNodes) planar_ = planarNodes(t, cloud_.nx.data(), cloud_.ny.data(), cloud_.nz.data());
    if (options_.planarNodes && options_.flatLeaves) {
      flat_ = flatLeaves(t, planar_, cloud_.x.data(), cloud_.y.data(), cloud_.z.data());
    }
    patchRows_ = {t.patchBegin, t.patchEnd};
    compileDirect();
    setupLap("direct-lists", stage);
    planFarField();
    setupLap("far-plan", stage);
    planM2l();
    setupLap("m2l-operators", stage);
    setupSeconds_ = timer.seconds();
  }

  std::string name() const override { return "mlfmm"; }

  // The groups are the tree's nodes (group g = node g), by patch id: they
  // nest; the pair blocks name leaves only.
  PatchGroups groupsForVisibility() const override {
    const BoxTree& t = split_.tree;
    PatchGroups g;
    g.begin.push_back(0);
    for (int node = 0; node < t.nodes(); ++node) {
      for (Index r = t.patchBegin[at(node)]; r < t.patchEnd[at(node)]; ++r) g.ids.push_back(t.order[static_cast<size_t>(r)]);
      g.begin.push_back(static_cast<Index>(g.ids.size()));
    }
    return g;
  }

  // Every far entry classified once, the partial ones refined over the
  // tree (methods/occluded_lists.hpp); the exact hidden check only for
  // pairs of at most a leaf pair's patch pairs, where its rays are those
  // the refined pairs' P2P would need anyway.
  FarFieldOcclusionResult occludeFarField(const FarFieldClassifier& classifier) override {
    return occlude(classifier, false);
  }

  // The same by blocks: the proofs, then screens, classify (fewer
  // ray), so every pair they cannot settle is refined to leaf blocks
  FarFieldOcclusionResult occludeFarFieldByBlocks(const FarFieldClassifier& classifier) override {
    return occlude(classifier, true);
  }

  void apply(const RgbField& x, RgbField& y) override {
    stages_.clear();
    const Index n = cloud_.size();
    const BoxTree& t = split_.tree;
    Timer timer;
    RgbField xs(n, 3);
    for (Index r = 0; r < n; ++r) xs.row(r) = x.row(t.order[static_cast<size_t>(r)]);
    setWeights(cloud_, xs, weights_);
    RgbField ys = RgbField::Zero(n, 3);

    gatherList(cloud_, patchRows_, directTargets_, cloud_, weights_, directSources_, ys);
    for (const InPlaneRun& run : inPlane_) {
      gatherList(cloud_, patchRows_, run.targets, cloud_, weights_, run.sources, ys, run.plane);
    }
    if (!directPointTargets_.empty()) {
      gatherList(cloud_, patchRows_, directPointTargets_, pointCloud_, weights_, directPointSources_, ys);
    }
    lap("P2P", timer);
    if (multipoleNodes_ > 0) {
      p2m();
      lap("P2M", timer);
      m2m();
      lap("M2M", timer);
    }
    if (localNodes_ > 0) {
      m2l();
      lap("M2L", timer);
      p2l();
      lap("P2L", timer);
      l2l();
      lap("L2L", timer);
      l2p(ys);
      lap("L2P", timer);
    }
    if (!m2pTargets_.empty()) {
      m2p(ys);
      lap("M2P", timer);
    }
    y.resize(n, 3);
    for (Index r = 0; r < n; ++r) y.row(t.order[static_cast<size_t>(r)]) = ys.row(r);
    // The largest error the admitted mixed pairs can have caused, for this x
    if (budget_) {
      lastMixedBound_ = budget_->realisedBound(xs);
      lap("mixed-bound", timer);
    }
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  std::size_t setupBytes() const override {
    std::size_t bytes = cloud_.bytes() + pointCloud_.bytes() + sizeof(double) * rowReach_.size() +
                        sizeof(Real) * (multipoles_.size() + locals_.size());
    bytes += sizeof(int) * static_cast<std::size_t>(lists_.far.entries() + lists_.m2p.entries() +
                                                    lists_.p2l.entries() + lists_.direct.entries());
    std::vector<const std::vector<Ranges>*> compiled = {&directSources_, &directPointSources_};
    for (const InPlaneRun& run : inPlane_) compiled.push_back(&run.sources);
    for (const auto* list : compiled) {
      for (const Ranges& r : *list) bytes += sizeof(Ranges::value_type) * r.size();
    }
    if (perOffset_) bytes += perOffset_->bytes();
    return bytes;
  }

  nlohmann::json parameters() const override {
    const BoxTree& t = split_.tree;
    const double total = static_cast<double>(cloud_.size()) * static_cast<double>(cloud_.size());
    const auto share = [&](Index pairs) { return total > 0 ? static_cast<double>(pairs) / total : 0.0; };
    Index largestLeaf = 0;
    for (int leaf : t.leaves) largestLeaf = std::max(largestLeaf, t.patchesIn(leaf));
    const MixedPairBudget::Counts mixed = budget_ ? budget_->counts() : MixedPairBudget::Counts{};
    nlohmann::json j = {
        {"precision", sizeof(Real) == 4 ? "float" : "double"},
        {"leaf_size", options_.leafSize},
        {"order", options_.order},
        {"interpolation_points", points_},
        {"theta", options_.theta},
        {"source_moments", options_.sourceMoments},
        // The polygon rule's band carried by the far field (methods/band_model.hpp)
        {"band_carried", !rowReach_.empty()},
        {"tree",
         {{"normal_classes", split_.roots.size()},
          {"shared_cube", options_.sharedCube},
          {"levels", split_.depth + 1},
          {"nodes", t.nodes()},
          {"leaves", t.leaves.size()},
          {"largest_leaf", largestLeaf}}},
        {"lists",
         {{"far_m2l_entries", lists_.far.entries()},
          {"far_m2p_entries", lists_.m2p.entries()},
          {"far_p2l_entries", lists_.p2l.entries()},
          {"direct_p2p_entries", lists_.direct.entries()},
          {"direct_p2p_entries_point", directPointEntries_},
          {"direct_p2p_entries_in_plane", inPlaneEntries()},
          {"node_pairs_visited", lists_.nodePairsVisited},
          {"multipole_nodes", multipoleNodes_},
          {"local_nodes", localNodes_}}},
        {"patch_pairs",
         {{"zero", lists_.zeroPairs},
          {"zero_by_shape", lists_.shapeZeroPairs},
          {"facing_far_field", lists_.farPairs},
          {"mixed_dropped", lists_.mixedZeroPairs},
          {"mixed_far_field", lists_.mixedFarPairs},
          {"direct", lists_.directPairs},
          {"direct_mixed", lists_.directMixedPairs},
          // Of "direct": the pairs of the zero chunks dropped from P2P (methods/zero_chunks.hpp)
          {"direct_zero_chunks", zeroChunks_.pairs},
          {"hidden", lists_.hiddenPairs}}},
        {"pair_shares",
         {{"zero", share(lists_.zeroPairs)},
          {"zero_by_shape", share(lists_.shapeZeroPairs)},
          {"facing_far_field", share(lists_.farPairs)},
          {"mixed_dropped", share(lists_.mixedZeroPairs)},
          {"mixed_far_field", share(lists_.mixedFarPairs)},
          {"direct", share(lists_.directPairs)},
          {"hidden", share(lists_.hiddenPairs)}}},
        {"mixed_criterion",
         {{"tolerance", options_.mixedTolerance},
          {"radiosity_bound", options_.radiosityBound > 0.0
                                  ? nlohmann::json(options_.radiosityBound)
                                  : nlohmann::json("from the scene's power balance")},
          {"screened_node_pairs", mixed.screenedNodePairs},
          {"sampled_pairs", mixed.sampledPairs},
          {"checked_node_pairs", mixed.checkedNodePairs},
          {"checked_pairs", mixed.checkedPairs},
          {"check_cap_pairs", budget_ ? budget_->maxCheckedPairs() : 0.0},
          {"capped_node_pairs", mixed.cappedNodePairs},
          {"refined_after_cap_node_pairs", mixed.refinedAfterCapNodePairs},
          {"admitted_node_pairs", budget_ ? budget_->admitted().size() : 0},
          {"admitted_on_bound_node_pairs", mixed.boundAdmittedNodePairs},
          {"order", mixedOrderName(options_.mixedOrder)},
          {"candidates", lists_.mixedCandidates},
          {"survey_node_pairs_visited", lists_.surveyNodePairsVisited},
          {"largest_budget_spent", budget_ ? budget_->largestSpent() : 0.0},
          {"last_apply_error_bound", lastMixedBound_}}},
        {"zero_by_shape",
         {{"enabled", byShape_ != nullptr},
          {"shapes", byShape_ ? byShape_->facing.shapes : 0},
          {"shape_pairs_never_facing", byShape_ ? byShape_->facing.pairsNever : 0},
          {"shape_proof_seconds", byShape_ ? byShape_->facing.seconds : 0.0},
          {"patch_pairs", lists_.shapeZeroPairs},
          {"node_pairs", lists_.shapeZeroNodePairs},
          {"node_pairs_bounds_zero", lists_.shapeZeroBoundsZero},
          {"node_pairs_bounds_mixed", lists_.shapeZeroBoundsMixed},
          {"node_pairs_bounds_facing", lists_.shapeZeroBoundsFacing}}},
        {"tree_setup_seconds", setupSeconds_},
        {"partition", partition()},
    };
    j["m2l_offsets"] = toJson(m2lOffsets(), sizeof(Real) * 9 * static_cast<std::size_t>(points_) *
                                                static_cast<std::size_t>(points_));
    j["m2l_per_offset"] = toJson(perOffset_.get());
    j["m2l_per_offset"].update({{"min_entries", options_.m2lPerOffsetMinEntries},
                                {"rank_tolerance", options_.m2lRankTolerance},
                                {"by_symmetry", options_.m2lBySymmetry},
                                {"task_entries", options_.m2lTaskEntries},
                                {"mode", perOffset_ ? "per-offset" : "on-the-fly"},
                                {"cost_share", options_.m2lCostShare}});
    // Planar nodes (P2M, L2P and per-offset M2L take their one normal)
    j["planar_nodes"] = {{"enabled", options_.planarNodes}, {"nodes", planar_.empty() ? Index{0} : planar_.count()}};
    j["flat_leaves"] = {{"enabled", !flat_.empty()}, {"leaves", flat_.count()}};
    j["zero_chunks"] = {{"enabled", options_.zeroChunks},
                        {"chunk", kZeroChunk},
                        {"chunks", zeroChunks_.chunks},
                        {"patch_pairs", zeroChunks_.pairs},
                        {"seconds", zeroChunksSeconds_}};
    if (!farVisibility_.is_null()) j["far_visibility"] = farVisibility_;
    nlohmann::json setup = nlohmann::json::object();
    for (const StageTime& st : setupStages_) setup[st.name] = st.seconds;
    const DualTreeLists::Stages& ts = lists_.stages;
    setup["traversal_steps"] = {{"classify_and_screen", ts.classifyAndScreen},
                                {"reserve", ts.reserve},
                                {"check", ts.check},
                                {"visit", ts.visit},
                                {"lists", ts.lists},
                                {"survey", ts.survey},
                                {"plan_screen", ts.planScreen},
                                {"plan_check", ts.planCheck},
                                {"plan_admit", ts.planAdmit}};
    j["setup_stages"] = setup;
    j["summary"] = fmt::format(
        "mlfmm tree: {} normal classes, {} levels, {} nodes, {} leaves (leaf size {}, largest {}); "
        "lists: {} M2L, {} M2P, {} P2L, {} P2P entries; patch pairs: {:.2f}% zero "
        "({:.2f}% by shape, {} node pairs, {} of them mixed by their bounds), "
        "{:.2f}% facing far field (order {}), {:.3f}% direct ({:.1f} per patch, "
        "{:.1f} of them mixed, {:.1f} in zero chunks); mixed pairs admitted (--mixed-tol {:g}): "
        "{:.3f}% dropped, {:.3f}% far field; {} mixed node pairs screened, {} admitted on their "
        "bounds, {} checked exactly ({:.1f} pairs per patch of a cap of {:.0f}), {} refused by "
        "the cap",
        split_.roots.size(), split_.depth + 1, t.nodes(), t.leaves.size(), options_.leafSize,
        largestLeaf, lists_.far.entries(), lists_.m2p.entries(), lists_.p2l.entries(),
        lists_.direct.entries(), 100 * share(lists_.zeroPairs), 100 * share(lists_.shapeZeroPairs),
        lists_.shapeZeroNodePairs, lists_.shapeZeroBoundsMixed, 100 * share(lists_.farPairs),
        options_.order, 100 * share(lists_.directPairs),
        cloud_.size() ? static_cast<double>(lists_.directPairs) / static_cast<double>(cloud_.size())
                      : 0.0,
        cloud_.size()
            ? static_cast<double>(lists_.directMixedPairs) / static_cast<double>(cloud_.size())
            : 0.0,
        cloud_.size() ? static_cast<double>(zeroChunks_.pairs) / static_cast<double>(cloud_.size())
                      : 0.0,
        options_.mixedTolerance, 100 * share(lists_.mixedZeroPairs),
        100 * share(lists_.mixedFarPairs), mixed.screenedNodePairs, mixed.boundAdmittedNodePairs,
        mixed.checkedNodePairs,
        cloud_.size() ? static_cast<double>(mixed.checkedPairs) / static_cast<double>(cloud_.size())
                      : 0.0,
        budget_
            ? budget_->maxCheckedPairs() / std::max<double>(1.0, static_cast<double>(cloud_.size()))
            : 0.0,
        mixed.cappedNodePairs);
    return j;
  }

 private:
  // The MPI partition estimate of the metrics (morton_partition.hpp), made
  // on the first call for these lists: it walks every list row for six rank
  // counts (about 20 CPU-seconds on A at 1e6), and the CLI reads
  // parameters() several times a solve. Not thread-safe (nor is
  // parameters()): one caller at a time.
  const nlohmann::json& partition() const {
    if (!partition_) partition_ = partitionJson(split_.tree, lists_, points_, farCosts(), sizeof(Real));
    return *partition_;
  }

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
  const M2lOffsetCount& m2lOffsets() const {
    if (!m2lOffsets_) m2lOffsets_ = countM2lOffsets(split_.tree, lists_.far, split_.roots);
    return *m2lOffsets_;
  }

  // The patches in tree row order for the mixed pairs' exact check
  RowPatches rowPatches(const Patches& patches, const KernelFrame& frame, const Vec3Field& centres) const {
    const BoxTree& t = split_.tree;
    const auto n = static_cast<size_t>(patches.size());
    RowPatches rows;
    for (auto* v : {&rows.x, &rows.y, &rows.z, &rows.nx, &rows.ny, &rows.nz, &rows.areaOverPi}) v->resize(n);
    for (size_t r = 0; r < n; ++r) {
      const Index id = t.order[r];
      rows.x[r] = centres(id, 0);
      rows.y[r] = centres(id, 1);
      rows.z[r] = centres(id, 2);
      rows.nx[r] = patches.normal(id, 0);
      rows.ny[r] = patches.normal(id, 1);
      rows.nz[r] = patches.normal(id, 2);
      rows.areaOverPi[r] = frame.areaFromWorld(patches.area(id)) * std::numbers::inv_pi;
    }
    // The moment rule's terms in the budget's errors (mixed_pairs.hpp)
    if (options_.sourceMoments) {
      for (auto& m : rows.moment) m.resize(n);
      for (size_t r = 0; r < n; ++r) {
        double m[6];
        secondMomentInFrame(patches, frame, t.order[r], m);
        for (size_t e = 0; e < 6; ++e) rows.moment[e][r] = m[e];
      }
    }
    return rows;
  }

  // w per row: the option's bound, or the scene's
  std::vector<double> rowBounds(const Patches& patches) const {
    const BoxTree& t = split_.tree;
    const std::vector<double> byId = options_.radiosityBound > 0.0
                                         ? std::vector<double>(static_cast<size_t>(patches.size()), options_.radiosityBound)
                                         : radiosityBounds(patches);
    std::vector<double> rows(byId.size());
    for (size_t r = 0; r < rows.size(); ++r) rows[r] = byId[static_cast<size_t>(t.order[r])];
    return rows;
  }

  // occludeFarField(ByBlocks)
  FarFieldOcclusionResult occlude(const FarFieldClassifier& classifier, bool blocks) {
    // The visibility correction removes the rule's F pair by pair, which the
    // carried band's far field does not hold beyond the edges (band_model.hpp)
    if (!rowReach_.empty()) throw std::logic_error("mlfmm: visibility with the band carried (use BandModel::Sum)");
    Timer timer;
    const long long cap = static_cast<long long>(options_.leafSize) * options_.leafSize;
    const NodePairProof prove = [&](int a, int b) {
      return classifier.culled(a, b) ? FarClass::Visible
             : classifier.provedHidden(a, b) ? FarClass::Hidden
                                             : FarClass::Partial;
    };
    const NodePairClassifier byRays = [&](int a, int b, FarClassCounts& c) {
      return classifier.classify(a, b, c, cap);
    };
    // Under blocks the proofs, then above the leaves a spread screen of
    // kNodeScreenReceivers segments (visible keeps the expansion, else
    // refine; never hidden); a leaf pair is left to the blocks' screen.
    // Counted as classify counts
    const NodePairClassifier byScreen = [&](int a, int b, FarClassCounts& c) {
      FarClass k = prove(a, b);
      ++c.interactions;
      if (k == FarClass::Visible) ++c.culled;
      if (k == FarClass::Hidden) ++c.hidden, ++c.provedHidden;
      if (k != FarClass::Partial) return k;
      if (!(split_.tree.isLeaf(a) && split_.tree.isLeaf(b))) {
        k = classifier.screenBlock(a, b, c, kNodeScreenReceivers);
      }
      ++(k == FarClass::Visible ? c.visible : c.partial);
      return k;
    };
    const BlockScreen screen = [&](int a, int b, FarClassCounts& c) {
      return classifier.screenBlock(a, b, c);
    };
    OccludedLists o = occludeLists(split_, boxes_, std::move(lists_), points_, farCosts(),
                                   blocks ? byScreen : byRays, prove,
                                   blocks ? screen : BlockScreen{});
    lists_ = std::move(o.lists);
    partition_.reset();  // estimated from the lists: those before were others
    compileDirect();
    planFarField();
    planM2l();
    FarFieldOcclusionResult out;
    out.direct.pairs = std::move(o.pairByPair);
    out.direct.directed = true;
    out.far = o.counts;
    out.sampledBlocks = std::move(o.sampledBlocks);
    out.blocksScreened = o.blocksScreened;
    out.blocksHidden = o.blocksHidden;
    out.blocksVisible = o.blocksVisible;
    out.seconds = timer.seconds();
    farVisibility_ = farClassJson(out.far, out.seconds);
    farVisibility_["refined_node_pairs"] = o.refinedNodePairs;
    farVisibility_["partial_leaf_pairs"] = o.partialLeafPairs;
    farVisibility_["hidden_patch_pairs"] = lists_.hiddenPairs;
    farVisibility_["p2p_entries"] = o.directEntries;
    farVisibility_["p2p_entries_culled"] = o.directCulled;
    farVisibility_["p2p_entries_proved_hidden"] = o.directHidden;
    if (blocks) {
      farVisibility_["blocks_screened"] = out.blocksScreened;
      farVisibility_["blocks_hidden"] = out.blocksHidden;
      farVisibility_["blocks_visible"] = out.blocksVisible;
      farVisibility_["blocks_proved"] = o.blocksProved;
      farVisibility_["blocks_sampled"] = out.sampledBlocks.size();
    }
    return out;
  }

  // The carried band (methods/band_model.hpp): each row's band edge, and
  // the sources as points for the P2P pairs beyond every edge.
  void carryBand() {
    rowReach_.resize(rowSize_.size());
    for (size_t r = 0; r < rowSize_.size(); ++r) {
      const double s = rowSize_[r];
      rowReach_[r] = options_.pointBeyondBand.bandAt(s) * s;
    }
    pointCloud_.x = cloud_.x;
    pointCloud_.y = cloud_.y;
    pointCloud_.z = cloud_.z;
    pointCloud_.nx = cloud_.nx;
    pointCloud_.ny = cloud_.ny;
    pointCloud_.nz = cloud_.nz;
    pointCloud_.areaOverPi = cloud_.areaOverPi;
  }

  // The P2P lists compiled against the patch rows, and their targets: with
  // the band carried, the leaf pairs beyond every source's band edge apart,
  // as point pairs.
  void compileDirect() {
    const BoxTree& t = split_.tree;
    directPointSources_.clear();
    directPointEntries_ = 0;
    inPlane_.clear();
    // With moments, the sources in a coordinate plane apart (their own kernel)
    const auto compileMoment = [&](const InteractionList& list) {
      if (!options_.inPlaneP2p || !cloud_.hasMoments() || flat_.empty()) {
        directSources_ = compileList(list, patchRows_);
        return;
      }
      const InPlaneLists split = splitByPlane(list, flat_, planar_);
      directSources_ = compileList(split.general, patchRows_);
      for (const InPlaneList& p : split.planes) {
        inPlane_.push_back({p.plane, compileList(p.list, patchRows_), {}, p.list.entries()});
      }
    };
    if (rowReach_.empty()) {
      compileMoment(lists_.direct);
    } else {
      const SplitDirectList split = splitAtBandEdge(lists_.direct, t, rowReach_);
      compileMoment(split.moment);
      directPointSources_ = compileList(split.point, patchRows_);
      directPointEntries_ = split.point.entries();
    }
    std::vector<std::vector<Ranges>*> compiledLists = {&directSources_, &directPointSources_};
    for (InPlaneRun& run : inPlane_) compiledLists.push_back(&run.sources);
    zeroChunks_ = {};
    if (options_.zeroChunks) {
      Timer timer;
      for (auto* compiled : compiledLists) {
        if (compiled->empty()) continue;
        const ZeroChunkCounts c = dropZeroChunks(cloud_, patchRows_, t.leaves, *compiled);
        zeroChunks_.chunks += c.chunks;
        zeroChunks_.pairs += c.pairs;
      }
      zeroChunksSeconds_ = timer.seconds();
    }
    const auto targetsOf = [&](const std::vector<Ranges>& compiled) {
      std::vector<int> leaves;
      for (int leaf : t.leaves) {
        if (!compiled.empty() && !compiled[static_cast<size_t>(leaf)].empty()) leaves.push_back(leaf);
      }
      return leaves;
    };
    directTargets_ = targetsOf(directSources_);
    directPointTargets_ = targetsOf(directPointSources_);
    for (InPlaneRun& run : inPlane_) run.targets = targetsOf(run.sources);
  }

  // Which nodes carry multipoles (the far sources and everything below
  // them: M2M needs all children) and locals (the far targets and below:
  // L2L pushes to the leaves), their storage slots, and the per-level work.
  void planFarField() {
    const BoxTree& t = split_.tree;
    const int nodes = t.nodes();
    if (options_.sourceMoments && lists_.p2l.entries() > 0) {
      throw std::logic_error("mlfmm: P2L entries with source moments (FarCosts::p2l is off)");
    }
    // Planned anew after the visibility's refinement changes the lists
    for (auto* v : {&farTargets_, &p2lTargets_, &m2pTargets_, &p2mLeaves_, &l2pLeaves_}) v->clear();
    multipoleNodes_ = localNodes_ = 0;
    std::vector<char> needM(at(nodes), 0), needL(at(nodes), 0);
    for (int target = 0; target < nodes; ++target) {
      const auto far = lists_.far.of(target), m2p = lists_.m2p.of(target), p2l = lists_.p2l.of(target);
      if (!far.empty()) farTargets_.push_back(target);
      if (!p2l.empty()) p2lTargets_.push_back(target);
      if (!m2p.empty()) m2pTargets_.push_back(target);
      if (!far.empty() || !p2l.empty()) needL[at(target)] = 1;
      for (int s : far) needM[at(s)] = 1;
      for (int s : m2p) needM[at(s)] = 1;
    }
    // Parents precede children in the forest (breadth first per class)
    for (int node = 0; node < nodes; ++node) {
      const int p = t.parent[at(node)];
      if (p < 0) continue;
      needM[at(node)] |= needM[at(p)];
      needL[at(node)] |= needL[at(p)];
    }
    mSlot_.assign(at(nodes), -1);
    lSlot_.assign(at(nodes), -1);
    octant_.assign(at(nodes), 0);
    m2mLevels_.assign(at(split_.depth) + 1, {});
    l2lLevels_.assign(at(split_.depth) + 1, {});
    for (int node = 0; node < nodes; ++node) {
      const auto u = at(node);
      const int p = t.parent[u];
      if (p >= 0) {
        for (int d = 0; d < 3; ++d) octant_[u] |= (t.centre[u][d] > t.centre[at(p)][d] ? 1 : 0) << (2 - d);
      }
      if (needM[u]) {
        mSlot_[u] = multipoleNodes_++;
        (t.isLeaf(node) ? p2mLeaves_ : m2mLevels_[at(t.level[u])]).push_back(node);
      }
      if (needL[u]) {
        lSlot_[u] = localNodes_++;
        if (p >= 0 && needL[at(p)]) l2lLevels_[at(t.level[u])].push_back(node);
        if (t.isLeaf(node)) l2pLeaves_.push_back(node);
      }
    }
    const auto block = static_cast<size_t>(9 * points_);
    multipoles_.assign(block * static_cast<size_t>(multipoleNodes_), Real(0));
    locals_.assign(block * static_cast<size_t>(localNodes_), Real(0));
    for (int o = 0; o < 8; ++o) m2m_[at(o)] = basis_.childToParent(o).template cast<Real>();
  }

  Real* multipole(int node) { return multipoles_.data() + at(mSlot_[at(node)]) * at(9 * points_); }
  Real* local(int node) { return locals_.data() + at(lSlot_[at(node)]) * at(9 * points_); }
  using Block = Eigen::Map<Eigen::Matrix<Real, Eigen::Dynamic, 9>>;

  // P2M: M_a = sum_j S_a(c_j) (A_j / pi) x_j n_j, 3 channels x 3 components,
  // per leaf as one product W^T Q (W: the rows' weights, #rows by P, or
  // factored on a flat leaf; Q: the
  // rows' 9 values), which vectorises where a loop over points and
  // components per row did not.
  void p2m() {
    overLeaves(p2mLeaves_, cloud_.hasMoments(), [&](int leaf, Index r0, Index rows, const RowWeights& w, Values& q) {
      q.resize(rows, 9);
      Block to(multipole(leaf), points_, 9);
      if (isPlanar(leaf)) {
        // M = n (x) W^T c: a third of the product
        for (Index r = 0; r < rows; ++r) {
          const auto i = static_cast<size_t>(r0 + r);
          q(r, 0) = weights_.r[i], q(r, 1) = weights_.g[i], q(r, 2) = weights_.b[i];
        }
        Eigen::Matrix<Real, Eigen::Dynamic, 3> m(points_, 3);
        if (flat_.flat(leaf)) {
          // The rows' sums of p^2 (3 p^2) weights, expanded along the flat axis
          const Eigen::Matrix<Real, Eigen::Dynamic, 3> sums = w.transpose() * q.leftCols(3);
          expandFlat<Real>(basis_, flat_.axis[at(leaf)], flat_.xi[at(leaf)], cloud_.hasMoments(), sums, m);
        } else {
          m.noalias() = w.transpose() * q.leftCols(3);
        }
        to = normalOuter(leaf, m);
        return;
      }
      for (Index r = 0; r < rows; ++r) {
        const auto i = static_cast<size_t>(r0 + r);
        const Real n[3] = {cloud_.nx[i], cloud_.ny[i], cloud_.nz[i]};
        const Real c[3] = {weights_.r[i], weights_.g[i], weights_.b[i]};
        for (int ch = 0; ch < 3; ++ch) {
          for (int d = 0; d < 3; ++d) q(r, 3 * ch + d) = c[ch] * n[d];
        }
      }
      to.noalias() = w.transpose() * q;
    });
  }

  bool isPlanar(int node) const { return !planar_.empty() && planar_.planar[at(node)]; }

  // n . B per channel (P by 3) for a planar node's normal n and a block B of
  // 9 columns (channel x component)
  template <typename B>
  Eigen::Matrix<Real, Eigen::Dynamic, 3> normalDot(int node, const B& block) const {
    const Vec3& n = planar_.normal[at(node)];
    Eigen::Matrix<Real, Eigen::Dynamic, 3> out(points_, 3);
    for (int ch = 0; ch < 3; ++ch) {
      out.col(ch) = static_cast<Real>(n[0]) * block.col(3 * ch) +
                    static_cast<Real>(n[1]) * block.col(3 * ch + 1) +
                    static_cast<Real>(n[2]) * block.col(3 * ch + 2);
    }
    return out;
  }

  // n (x) m: the 9 columns (channel x component) n_d m_ch of a planar
  // node's normal n and values m (P by 3), normalDot's other way
  Eigen::Matrix<Real, Eigen::Dynamic, 9> normalOuter(
      int node, const Eigen::Matrix<Real, Eigen::Dynamic, 3>& m) const {
    const Vec3& n = planar_.normal[at(node)];
    Eigen::Matrix<Real, Eigen::Dynamic, 9> out(points_, 9);
    for (int ch = 0; ch < 3; ++ch) {
      for (int d = 0; d < 3; ++d) out.col(3 * ch + d) = static_cast<Real>(n[d]) * m.col(ch);
    }
    return out;
  }

  // body(leaf, first row, rows, the rows' weights, a scratch #rows by 9)
  // for every leaf of `leaves`, in parallel, each thread with its own
  // weights and scratch.
  using RowWeights = LeafWeightMatrix<Real>;
  using Values = Eigen::Matrix<Real, Eigen::Dynamic, 9>;
  template <class Body>
  void overLeaves(const std::vector<int>& leaves, bool moments, Body body) {
    const BoxTree& t = split_.tree;
    const auto count = static_cast<Index>(leaves.size());
#pragma omp parallel
    {
      RowWeights w;
      Values scratch;
      LeafRows<Real> rows;
      std::vector<Real> axes;
#pragma omp for schedule(dynamic, 4)
      for (Index k = 0; k < count; ++k) {
        const int leaf = leaves[static_cast<size_t>(k)];
        const Index r0 = t.patchBegin[at(leaf)];
        leafWeights(leaf, moments, rows, axes, w);
        body(leaf, r0, t.patchEnd[at(leaf)] - r0, w, scratch);
      }
    }
  }

  // The interpolation weights of a leaf's rows, #rows by P: S_a(c_r), or
  // with moments (P2M under the moment rule) S_a(c_r) + 1/2 M_r : Hess S_a(c_r),
  // the moment rule applied to the interpolated kernel (M in the kernel
  // frame, so the cell's 1/h^2). A flat leaf's are its factored weights
  // (methods/flat_leaves.hpp): #rows by p^2, or 3 p^2 with moments. All
  // rows at once (methods/leaf_weights.hpp); rows and axes are scratch.
  void leafWeights(int leaf, bool moments, LeafRows<Real>& rows, std::vector<Real>& axes,
                   RowWeights& out) const {
    const BoxTree& t = split_.tree;
    const auto u = at(leaf);
    const Index r0 = t.patchBegin[u], n = t.patchEnd[u] - r0;
    const double inv = 1.0 / t.halfWidth[u];
    const Real* xyz[3] = {cloud_.x.data(), cloud_.y.data(), cloud_.z.data()};
    for (int k = 0; k < 3; ++k) {
      std::vector<Real>& xi = rows.xi[at(k)];
      xi.resize(static_cast<size_t>(n));
      const double c = t.centre[u][k];
      for (Index r = 0; r < n; ++r) {
        xi[static_cast<size_t>(r)] = std::clamp(
            static_cast<Real>((static_cast<double>(xyz[k][static_cast<size_t>(r0 + r)]) - c) * inv),
            Real(-1), Real(1));
      }
    }
    // M / h^2, halved: the Hessian's factor in the cell's units
    const Real h2 = static_cast<Real>(0.5 * inv * inv);
    rows.moments = moments;
    for (size_t e = 0; e < 6; ++e) {
      rows.m[e].resize(moments ? static_cast<size_t>(n) : 0);
      for (Index r = 0; moments && r < n; ++r) {
        rows.m[e][static_cast<size_t>(r)] = h2 * cloud_.moment[e][static_cast<size_t>(r0 + r)];
      }
    }
    leafRowWeights(basis_, rows, flat_.flat(leaf) ? flat_.axis[u] : -1, axes, out);
  }

  // M2M, finest inner level first: a parent's multipole from its children's.
  void m2m() {
    const BoxTree& t = split_.tree;
    for (int level = split_.depth; level >= 0; --level) {
      const auto& nodes = m2mLevels_[at(level)];
      const auto count = static_cast<Index>(nodes.size());
#pragma omp parallel for schedule(dynamic, 1)
      for (Index k = 0; k < count; ++k) {
        const int node = nodes[static_cast<size_t>(k)];
        Block parent(multipole(node), points_, 9);
        parent.setZero();
        const int c0 = t.childBegin[at(node)], c1 = t.childEnd[at(node)];
        bool planar = isPlanar(node);
        for (int c = c0; planar && c < c1; ++c) planar = isPlanar(c);
        if (!planar) {
          for (int c = c0; c < c1; ++c) {
            parent.noalias() += m2m_[at(octant_[at(c)])] * Block(multipole(c), points_, 9);
          }
          continue;
        }
        // A planar node's multipole is n (x) m (as P2M makes it), its
        // children's too: M2M on the children's m = n_c . M_c, a third of
        // the product (exact to the normals' tolerance)
        Eigen::Matrix<Real, Eigen::Dynamic, 3> m =
            Eigen::Matrix<Real, Eigen::Dynamic, 3>::Zero(points_, 3);
        for (int c = c0; c < c1; ++c) {
          m.noalias() += m2m_[at(octant_[at(c)])] * normalDot(c, Block(multipole(c), points_, 9));
        }
        parent = normalOuter(node, m);
      }
    }
  }

  // The per-offset operators (methods/m2l_per_offset.hpp), unless M2L is on the fly
  void planM2l() {
    perOffset_.reset();
    m2lOffsets_.reset();
    if (options_.m2lPerOffsetMinEntries > 0) {
      perOffset_ = std::make_unique<M2lPerOffset<Real>>(split_.tree, lists_.far, basis_, options_.m2lPerOffsetMinEntries,
                                                        options_.m2lRankTolerance, options_.m2lBySymmetry,
                                                        options_.m2lTaskEntries, planar_);
    }
  }

  // M2L: L_a += sum_b d (d . M_b) / r^4, d = y_b - x_a (source point minus
  // target point), for every far pair, each target's sources in list order
  // (after the per-offset operators' entries, when there are any).
  void m2l() {
    std::fill(locals_.begin(), locals_.end(), Real(0));
    if (perOffset_) perOffset_->apply(multipoles_.data(), mSlot_, locals_.data(), lSlot_);
    const char* covered = perOffset_ ? perOffset_->covered().data() : nullptr;
    const auto count = static_cast<Index>(farTargets_.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (Index k = 0; k < count; ++k) {
      const int target = farTargets_[static_cast<size_t>(k)];
      const Index first = lists_.far.begin[static_cast<size_t>(target)];
      const auto sources = lists_.far.of(target);
      for (size_t j = 0; j < sources.size(); ++j) {
        if (!covered || !covered[static_cast<size_t>(first) + j]) m2lPair(target, sources[j]);
      }
    }
  }

  void m2lPair(int target, int source) {
    const BoxTree& t = split_.tree;
    const UnitGrid<Real> grid = unit_.view();
    m2lOnTheFly(grid, t.centre[at(source)] - t.centre[at(target)], static_cast<Real>(t.halfWidth[at(source)]),
                static_cast<Real>(t.halfWidth[at(target)]), multipole(source), local(target));
  }

  // P2L: L_a += sum_j d (d . n_j) w_j / r^4, d = c_j - x_a, for the
  // patches of every source leaf in the target's P2L list.
  void p2l() {
    const BoxTree& t = split_.tree;
    const int points = points_;
    // The sources, read by every target's loop
    const Real* __restrict sx = cloud_.x.data();
    const Real* __restrict sy = cloud_.y.data();
    const Real* __restrict sz = cloud_.z.data();
    const Real* __restrict snx = cloud_.nx.data();
    const Real* __restrict sny = cloud_.ny.data();
    const Real* __restrict snz = cloud_.nz.data();
    const Real* __restrict wr = weights_.r.data();
    const Real* __restrict wg = weights_.g.data();
    const Real* __restrict wb = weights_.b.data();
    const auto count = static_cast<Index>(p2lTargets_.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (Index k = 0; k < count; ++k) {
      const int target = p2lTargets_[static_cast<size_t>(k)];
      Real* __restrict l = local(target);
      const auto u = at(target);
      const Real ht = static_cast<Real>(t.halfWidth[u]);
      for (int source : lists_.p2l.of(target)) {
        const Index j0 = t.patchBegin[at(source)], j1 = t.patchEnd[at(source)];
        for (int a = 0; a < points; ++a) {
          const Real xa = static_cast<Real>(t.centre[u][0]) + ht * unit_.axes[0][at(a)];
          const Real ya = static_cast<Real>(t.centre[u][1]) + ht * unit_.axes[1][at(a)];
          const Real za = static_cast<Real>(t.centre[u][2]) + ht * unit_.axes[2][at(a)];
          Real l0 = 0, l1 = 0, l2 = 0, l3 = 0, l4 = 0, l5 = 0, l6 = 0, l7 = 0, l8 = 0;
#pragma omp simd reduction(+ : l0, l1, l2, l3, l4, l5, l6, l7, l8)
          for (Index j = j0; j < j1; ++j) {
            const Real dx = sx[j] - xa, dy = sy[j] - ya, dz = sz[j] - za;
            const Real r2 = dx * dx + dy * dy + dz * dz;
            const Real nd = (dx * snx[j] + dy * sny[j] + dz * snz[j]) / (r2 * r2);
            const Real s0 = nd * wr[j], s1 = nd * wg[j], s2 = nd * wb[j];
            l0 += dx * s0; l1 += dy * s0; l2 += dz * s0;
            l3 += dx * s1; l4 += dy * s1; l5 += dz * s1;
            l6 += dx * s2; l7 += dy * s2; l8 += dz * s2;
          }
          const Real sums[9] = {l0, l1, l2, l3, l4, l5, l6, l7, l8};
          for (int comp = 0; comp < 9; ++comp) l[comp * points + a] += sums[comp];
        }
      }
    }
  }

  // M2P: y_i -= n_i . sum_b d (d . M_b) / r^4, d = y_b - c_i, for the
  // multipoles of every source in the target leaf's M2P list.
  void m2p(RgbField& ys) {
    const BoxTree& t = split_.tree;
    const int points = points_;
    const Real* __restrict ux = unit_.axes[0].data();
    const Real* __restrict uy = unit_.axes[1].data();
    const Real* __restrict uz = unit_.axes[2].data();
    const auto count = static_cast<Index>(m2pTargets_.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (Index k = 0; k < count; ++k) {
      const int target = m2pTargets_[static_cast<size_t>(k)];
      for (Index r = t.patchBegin[at(target)]; r < t.patchEnd[at(target)]; ++r) {
        const auto i = static_cast<size_t>(r);
        double acc[3] = {0, 0, 0};
        for (int source : lists_.m2p.of(target)) {
          const Real* __restrict m = multipole(source);
          const auto u = at(source);
          const Real hs = static_cast<Real>(t.halfWidth[u]);
          const Real ox = static_cast<Real>(t.centre[u][0]) - cloud_.x[i];
          const Real oy = static_cast<Real>(t.centre[u][1]) - cloud_.y[i];
          const Real oz = static_cast<Real>(t.centre[u][2]) - cloud_.z[i];
          const Real nx = cloud_.nx[i], ny = cloud_.ny[i], nz = cloud_.nz[i];
          Real c0 = 0, c1 = 0, c2 = 0;
#pragma omp simd reduction(+ : c0, c1, c2)
          for (int b = 0; b < points; ++b) {
            const Real dx = ox + hs * ux[b], dy = oy + hs * uy[b], dz = oz + hs * uz[b];
            const Real r2 = dx * dx + dy * dy + dz * dz;
            const Real nd = (nx * dx + ny * dy + nz * dz) / (r2 * r2);
            c0 += nd * (dx * m[b] + dy * m[points + b] + dz * m[2 * points + b]);
            c1 += nd * (dx * m[3 * points + b] + dy * m[4 * points + b] + dz * m[5 * points + b]);
            c2 += nd * (dx * m[6 * points + b] + dy * m[7 * points + b] + dz * m[8 * points + b]);
          }
          acc[0] += c0;
          acc[1] += c1;
          acc[2] += c2;
        }
        for (int ch = 0; ch < 3; ++ch) ys(r, ch) -= acc[ch];
      }
    }
  }

  // L2L, coarsest level first: a child's local += its parent's, interpolated.
  void l2l() {
    const BoxTree& t = split_.tree;
    for (int level = 1; level <= split_.depth; ++level) {
      const auto& nodes = l2lLevels_[at(level)];
      const auto count = static_cast<Index>(nodes.size());
#pragma omp parallel for schedule(dynamic, 4)
      for (Index k = 0; k < count; ++k) {
        const int node = nodes[static_cast<size_t>(k)];
        const Block parent(local(t.parent[at(node)]), points_, 9);
        Block to(local(node), points_, 9);
        if (!isPlanar(node)) {
          to.noalias() += m2m_[at(octant_[at(node)])].transpose() * parent;
          continue;
        }
        // Of a planar node's local (and its descendants', planar with the
        // same normal) only n . L is read (L2P; L2L commutes with n .), so
        // it takes n (x) (L2L of n . L): a third of the product
        const Eigen::Matrix<Real, Eigen::Dynamic, 3> l =
            m2m_[at(octant_[at(node)])].transpose() * normalDot(node, parent);
        to += normalOuter(node, l);
      }
    }
  }

  // L2P: y_i -= n_i . sum_a S_a(c_i) L_a, per channel; per leaf as one
  // product W L (W: the rows' weights, #rows by P, or factored on a flat
  // leaf), as P2M.
  void l2p(RgbField& ys) {
    // The receivers are points: no moments
    overLeaves(l2pLeaves_, false, [&](int leaf, Index r0, Index rows, const RowWeights& w, Values& v) {
      const Block local(this->local(leaf), points_, 9);
      if (isPlanar(leaf)) {
        // n . (W L) = W (n . L): a third of the product
        const Eigen::Matrix<Real, Eigen::Dynamic, 3> ln = normalDot(leaf, local);
        v.resize(rows, 9);
        if (flat_.flat(leaf)) {
          // Contracted along the flat axis once, then p^2 weights a row
          Eigen::Matrix<Real, Eigen::Dynamic, 3> lk(basis_.order() * basis_.order(), 3);
          contractFlat<Real>(basis_, flat_.axis[at(leaf)], flat_.xi[at(leaf)], ln, lk);
          v.leftCols(3).noalias() = w * lk;
        } else {
          v.leftCols(3).noalias() = w * ln;
        }
        for (Index r = 0; r < rows; ++r) {
          for (int ch = 0; ch < 3; ++ch) ys(r0 + r, ch) -= static_cast<double>(v(r, ch));
        }
        return;
      }
      v.noalias() = w * local;
      for (Index r = 0; r < rows; ++r) {
        const auto i = static_cast<size_t>(r0 + r);
        const Real n[3] = {cloud_.nx[i], cloud_.ny[i], cloud_.nz[i]};
        for (int ch = 0; ch < 3; ++ch) {
          ys(r0 + r, ch) -= static_cast<double>(n[0] * v(r, 3 * ch) + n[1] * v(r, 3 * ch + 1) + n[2] * v(r, 3 * ch + 2));
        }
      }
    });
  }

  void setupLap(const char* name, Timer& timer) {
    setupStages_.push_back({name, timer.seconds()});
    timer.restart();
  }

  void lap(const char* stage, Timer& timer) {
    stages_.push_back({stage, timer.seconds()});
    timer.restart();
  }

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
  std::vector<std::vector<int>> m2mLevels_, l2lLevels_;  // inner nodes with multipoles; nodes taking their parent's local
  std::vector<int> mSlot_, lSlot_, octant_;
  int multipoleNodes_ = 0, localNodes_ = 0;
  std::vector<Real> multipoles_, locals_;  // per slot: 9 columns (channel x component) of P points
  std::array<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>, 8> m2m_;
  UnitAxes<Real> unit_{basis_};  // the basis' unit grid in Real (basis_ is declared first)
  double setupSeconds_ = 0.0;
  std::unique_ptr<MixedPairBudget> budget_;  // null with --mixed-tol 0
  std::unique_ptr<ZeroByShape> byShape_;     // null when options_.zeroByShape is off
  mutable std::optional<M2lOffsetCount> m2lOffsets_;  // m2lOffsets(), of lists_.far
  std::unique_ptr<M2lPerOffset<Real>> perOffset_;  // null unless options_.m2lPerOffsetMinEntries > 0
  double lastMixedBound_ = 0.0;
  std::vector<StageTime> stages_, setupStages_;
  nlohmann::json farVisibility_;  // the far field's classes once occludeFarField ran
};

}  // namespace

std::unique_ptr<GatherOperator> makeMlfmm(const Patches& patches, const MlfmmOptions& options,
                                          Precision precision, const ShapeFacing* facing) {
  if (precision == Precision::Float) return std::make_unique<MlfmmOperator<float>>(patches, options, facing);
  return std::make_unique<MlfmmOperator<double>>(patches, options, facing);
}

}  // namespace radfmm
