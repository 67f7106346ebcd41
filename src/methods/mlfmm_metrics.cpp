// mlfmm's metrics: its parameters() and setup bytes (methods/mlfmm_operator.hpp).

#include <fmt/format.h>

#include <algorithm>

#include "methods/mlfmm_operator.hpp"

namespace radfmm {

template <typename Real>
std::size_t MlfmmOperator<Real>::setupBytes() const {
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

template <typename Real>
nlohmann::json MlfmmOperator<Real>::parameters() const {
  const BoxTree& t = split_.tree;
  const double total = static_cast<double>(cloud_.size()) * static_cast<double>(cloud_.size());
  const auto share = [&](Index pairs) {
    return total > 0 ? static_cast<double>(pairs) / total : 0.0;
  };
  Index largestLeaf = 0;
  for (int leaf : t.leaves) largestLeaf = std::max(largestLeaf, t.patchesIn(leaf));
  // Shape pairs the budget dropped whole (methods/bilinear_self.hpp); their
  // patch pairs count as zero by shape
  nlohmann::json dropped = nlohmann::json::array();
  for (const DroppedSelfPair& d : droppedSelf_) {
    dropped.push_back({{"shape", d.shape},
                       {"triangles", d.triangles},
                       {"unit_bound", d.unitBound},
                       {"spent", d.spend}});
  }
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
        {"dropped_self_pairs", dropped},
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
  j["planar_nodes"] = {{"enabled", options_.planarNodes},
                       {"nodes", planar_.empty() ? Index{0} : planar_.count()}};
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

template <typename Real>
const nlohmann::json& MlfmmOperator<Real>::partition() const {
  if (!partition_) {
    partition_ = partitionJson(split_.tree, lists_, points_, farCosts(), sizeof(Real));
  }
  return *partition_;
}

template <typename Real>
const M2lOffsetCount& MlfmmOperator<Real>::m2lOffsets() const {
  if (!m2lOffsets_) m2lOffsets_ = countM2lOffsets(split_.tree, lists_.far, split_.roots);
  return *m2lOffsets_;
}

template std::size_t MlfmmOperator<float>::setupBytes() const;
template nlohmann::json MlfmmOperator<float>::parameters() const;
template std::size_t MlfmmOperator<double>::setupBytes() const;
template nlohmann::json MlfmmOperator<double>::parameters() const;

}  // namespace radfmm
