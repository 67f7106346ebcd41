#include "methods/box_methods.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <span>

#include "core/error.hpp"
#include "boxes/box_tree.hpp"
#include "boxes/interaction_lists.hpp"
#include "core/timer.hpp"
#include "methods/box_count_rule.hpp"
#include "methods/box_layout.hpp"
#include "methods/expansions.hpp"
#include "methods/far_field_occlusion.hpp"
#include "methods/fmm_passes.hpp"

namespace radfmm {

const char* boxMethodName(BoxMethod m) {
  switch (m) {
    case BoxMethod::PreFmmS: return "pre-fmm-s";
    case BoxMethod::PreFmmR: return "pre-fmm-r";
    case BoxMethod::Slfmm: return "slfmm";
  }
  return "?";
}

namespace {

// Rows of every box's triangles stacked in box order, with offsets.
struct Stacked {
  Surface all;
  std::vector<Index> offsets;  // #B+1
};

// The rows of a stack of per-leaf parts as rows of the tree's leaf nodes.
NodeRows leafRows(const BoxTree& tree, const std::vector<Index>& offsets) {
  NodeRows rows;
  rows.begin.assign(static_cast<size_t>(tree.nodes()), 0);
  rows.end.assign(static_cast<size_t>(tree.nodes()), 0);
  for (size_t l = 0; l < tree.leaves.size() && l + 1 < offsets.size(); ++l) {
    const auto node = static_cast<size_t>(tree.leaves[l]);
    rows.begin[node] = offsets[l];
    rows.end[node] = offsets[l + 1];
  }
  return rows;
}

Stacked stack(const std::vector<const Surface*>& parts) {
  Stacked s;
  s.offsets.push_back(0);
  Index total = 0;
  for (const Surface* p : parts) s.offsets.push_back(total += p->size());
  s.all.centre.resize(total, 3);
  s.all.normal.resize(total, 3);
  s.all.area.resize(total);
  for (size_t b = 0; b < parts.size(); ++b) {
    const Index first = s.offsets[b], count = parts[b]->size();
    s.all.centre.middleRows(first, count) = parts[b]->centre;
    s.all.normal.middleRows(first, count) = parts[b]->normal;
    s.all.area.segment(first, count) = parts[b]->area;
  }
  return s;
}

nlohmann::json fitSummary(const std::vector<FitStats>& fits, Index exact) {
  std::vector<double> cond, kept, rank;
  for (const auto& f : fits) {
    cond.push_back(f.conditionNumber);
    kept.push_back(f.keptConditionNumber);
    rank.push_back(static_cast<double>(f.rank));
  }
  const auto quantiles = [](std::vector<double> v) -> nlohmann::json {
    if (v.empty()) return nullptr;
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) { return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)]; };
    return {{"min", v.front()}, {"median", at(0.5)}, {"p90", at(0.9)}, {"max", v.back()}};
  };
  return {{"fitted_boxes", fits.size()},
          {"exact_boxes", exact},
          {"condition_number", quantiles(cond)},
          {"kept_condition_number", quantiles(kept)},
          {"rank", quantiles(rank)}};
}

template <typename Real>
class BoxMethodOperator final : public GatherOperator, public FarFieldOcclusion {
 public:
  BoxMethodOperator(BoxMethod method, const Patches& patches, const BoxMethodOptions& options)
      : method_(method), options_(options) {
    validate(options_.surfaces);
    if (options_.boxes < 0) throw InputError("--boxes must be >= 1 (0: chosen from N)");
    if (!(options_.fitCutoff >= 0.0) || !(options_.fitCutoff < 1.0)) {
      throw InputError("--fit-cutoff must be in [0, 1)");
    }
    // Each setup stage timed by name (parameters' setup_stages): what a
    // K rule that minimises setup plus the run's applies needs modelled
    Timer timer;
    // Boxes: K from the cost model unless given
    int k = options_.boxes;
    if (k == 0) {
      layout_ = makeBoxLayout<Real>(patches, 1);
      const BoxCountChoice choice =
          chooseBoxCount(method_, layout_.sortedSurface.centre, options_.surfaces);
      k = choice.k;
      modelledCost_ = choice.cost;
      setupLap("K-rule", timer);
    }
    layout_ = makeBoxLayout<Real>(patches, k);
    if (options_.boxes != 0) modelledCost_ = applyCost(method_, layout_.grid, options_.surfaces);
    // One box: every pair is near, the apply is the direct sum and no
    // expansion is built (the cost model picks K = 1 where it predicts that
    // every K > 1 costs more than the direct sum).
    directSum_ = layout_.grid.k == 1;

    // The one-level tree and its lists: U the neighbourhood, V every other box
    tree_ = oneLevelTree(layout_.grid);
    lists_ = oneLevelLists(tree_, layout_.grid);
    patchRows_ = leafRows(tree_, layout_.grid.begin);
    setupLap("layout", timer);
    if (usesS()) {
      buildS();
      setupLap("S-expansions", timer);
    }
    if (usesR()) {
      buildR();
      setupLap("R-expansions", timer);
    }
    compileLists();
    setupLap("lists", timer);
  }

  std::string name() const override { return boxMethodName(method_); }

  // The method as its passes (box_methods.hpp): the one-level cases of
  // the upward (P2M) and downward (M2P | P2L | M2L, R-fit, L2P) passes.
  void apply(const RgbField& x, RgbField& y) override {
    stages_.clear();
    const Index n = layout_.sorted.size();
    Timer timer;

    // Values in box order, and their source weights
    RgbField xs(n, 3);
    for (Index r = 0; r < n; ++r) xs.row(r) = x.row(layout_.grid.order[static_cast<size_t>(r)]);
    setWeights(layout_.sorted, xs, patchWeights_);
    RgbField ys = RgbField::Zero(n, 3);

    p2p(ys);
    lap("P2P", timer);
    switch (method_) {
      case BoxMethod::PreFmmS:
        if (directSum_) break;
        p2m(xs);
        lap("P2M", timer);
        m2p(ys);
        lap("M2P", timer);
        break;
      case BoxMethod::PreFmmR:
        if (directSum_) break;
        p2l();
        lap("P2L", timer);
        break;
      case BoxMethod::Slfmm:
        if (directSum_) break;
        p2m(xs);
        lap("P2M", timer);
        m2l();
        lap("M2L", timer);
        break;
    }
    if (usesR()) {
      localFromCheck(ys);
      lap("R-fit", timer);
      l2p(ys);
      lap("L2P", timer);
    }

    // Back to patch id order
    y.resize(n, 3);
    for (Index r = 0; r < n; ++r) y.row(layout_.grid.order[static_cast<size_t>(r)]) = ys.row(r);
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  // The groups are the boxes, by patch id (grid.order, grid.begin).
  PatchGroups groupsForVisibility() const override {
    return {layout_.grid.order, layout_.grid.begin};
  }

  // Each far pair of boxes (V lists, symmetric in the one-level tree) is
  // classified once: a hidden pair leaves both boxes' V lists (its
  // expansions are no longer gathered: contribution 0); a partial one
  // moves to both U lists, so P2P sums its pairs by Eq. (2) and the
  // visibility correction scales them by V_ij, as in the near field.
  FarFieldOcclusionResult occludeFarField(const FarFieldClassifier& classifier) override {
    Timer timer;
    FarFieldOcclusionResult out;
    const int boxes = layout_.boxes();
    const auto boxOf = [](int node) { return node - 1; };  // oneLevelTree: leaf l is node l + 1
    std::vector<std::pair<int, int>> far;
    for (int b = 0; b < boxes; ++b) {
      const int node = tree_.leaves[static_cast<size_t>(b)];
      for (int s : lists_.u.of(node)) {
        if (boxOf(s) >= b) out.direct.pairs.emplace_back(b, boxOf(s));
      }
      for (int s : lists_.v.of(node)) {
        if (boxOf(s) > b) far.emplace_back(b, boxOf(s));
      }
    }
    std::vector<FarClass> classes(far.size(), FarClass::Visible);
    const auto count = static_cast<Index>(far.size());
    FarClassCounts counts;
#pragma omp parallel
    {
      FarClassCounts mine;
#pragma omp for schedule(dynamic, 64)
      for (Index k = 0; k < count; ++k) {
        const auto [a, b] = far[static_cast<size_t>(k)];
        classes[static_cast<size_t>(k)] = classifier.classify(a, b, mine);
      }
#pragma omp critical
      counts += mine;
    }
    // The lists again: V without the hidden and partial pairs, U with the partial
    std::vector<std::vector<int>> dropped(static_cast<size_t>(boxes)), refined(static_cast<size_t>(boxes));
    for (size_t k = 0; k < far.size(); ++k) {
      if (classes[k] == FarClass::Visible) continue;
      const auto [a, b] = far[k];
      auto& to = classes[k] == FarClass::Hidden ? dropped : refined;
      to[static_cast<size_t>(a)].push_back(b);
      to[static_cast<size_t>(b)].push_back(a);
      if (classes[k] == FarClass::Partial) out.direct.pairs.emplace_back(a, b);
    }
    InteractionLists lists;
    lists.u.begin.assign(1, 0);
    lists.v.begin.assign(1, 0);
    for (int node = 0; node < tree_.nodes(); ++node) {
      const int b = tree_.leafIndex[static_cast<size_t>(node)];
      if (node != 0 && b >= 0) {
        auto& moved = refined[static_cast<size_t>(b)];
        auto& gone = dropped[static_cast<size_t>(b)];
        std::sort(moved.begin(), moved.end());
        std::sort(gone.begin(), gone.end());
        const std::span<const int> near = lists_.u.of(node);
        std::vector<int> u(near.begin(), near.end());
        for (int s : moved) u.push_back(s + 1);
        std::sort(u.begin(), u.end());
        lists.u.source.insert(lists.u.source.end(), u.begin(), u.end());
        for (int s : lists_.v.of(node)) {
          if (!std::binary_search(moved.begin(), moved.end(), boxOf(s)) &&
              !std::binary_search(gone.begin(), gone.end(), boxOf(s))) {
            lists.v.source.push_back(s);
          }
        }
      }
      lists.u.begin.push_back(lists.u.entries());
      lists.v.begin.push_back(lists.v.entries());
    }
    lists_ = std::move(lists);
    compileLists();
    out.far = counts;
    out.seconds = timer.seconds();
    farVisibility_ = farClassJson(out.far, out.seconds);
    return out;
  }

  std::size_t setupBytes() const override {
    std::size_t bytes = layout_.sorted.bytes() + sCloud_.bytes() + rCheckCloud_.bytes() +
                        rProxyCloud_.bytes();
    for (const auto& e : sExpansions_) bytes += sizeof(double) * e.proxyFromSources.size();
    for (const auto& e : rExpansions_) bytes += sizeof(double) * e.proxyFromCheck.size();
    // The lists and their compiled ranges (the one-level V list has B^2 entries)
    bytes += sizeof(int) * static_cast<std::size_t>(lists_.u.entries() + lists_.v.entries());
    for (const auto* compiled : {&uSources_, &vSources_, &ownRProxies_}) {
      for (const Ranges& r : *compiled) bytes += sizeof(Ranges::value_type) * r.size();
    }
    return bytes;
  }

  nlohmann::json parameters() const override {
    const SurfaceOptions& s = options_.surfaces;
    nlohmann::json j = {
        {"precision", sizeof(Real) == 4 ? "float" : "double"},
        {"boxes", layout_.grid.k},
        {"boxes_chosen_by_cost_model", options_.boxes == 0},
        {"direct_sum", directSum_},
        {"modelled_kernel_evaluations", modelledCost_},
        {"non_empty_boxes", layout_.boxes()},
        {"proxies", s.proxies},
        {"checks", s.checks},
        {"radius_over_half_width", s.radius},
        {"fit_cutoff", options_.fitCutoff},
    };
    if (!farVisibility_.is_null()) j["far_visibility"] = farVisibility_;
    nlohmann::json setup = nlohmann::json::object();
    for (const StageTime& t : setupStages_) setup[t.name] = t.seconds;
    j["setup_stages"] = setup;
    if (usesS()) {
      j["s_proxy"] = strategyName(s.sProxy);
      j["s_check"] = strategyName(s.sCheck);
      j["s_fits"] = fitSummary(sFits_, sExact_);
    }
    if (usesR()) {
      j["r_proxy"] = strategyName(s.rProxy);
      j["r_check"] = strategyName(s.rCheck);
      j["r_fits"] = fitSummary(rFits_, rExact_);
    }
    return j;
  }

 private:
  std::span<const int> leaves() const { return tree_.leaves; }

  // P2P: every leaf's patches gather the patches of its U list.
  void p2p(RgbField& ys) const {
    gatherList(layout_.sorted, patchRows_, leaves(), layout_.sorted, patchWeights_, uSources_, ys);
  }

  // P2M: proxy values of every leaf's S-expansion from its patches' values,
  // Eq. (9): pinv(F(check <- proxy)) F(check <- patches) x.
  void p2m(const RgbField& xs) {
    RgbField sValues(sStack_.offsets.back(), 3);
    const int boxes = layout_.boxes();
#pragma omp parallel for schedule(dynamic, 1)
    for (int b = 0; b < boxes; ++b) {
      const auto& e = sExpansions_[static_cast<size_t>(b)];
      const Index first = sStack_.offsets[static_cast<size_t>(b)];
      const auto sources = xs.middleRows(layout_.begin(b), layout_.end(b) - layout_.begin(b));
      if (e.exact) {
        sValues.middleRows(first, sources.rows()) = sources;
      } else {
        sValues.middleRows(first, e.proxy.size()).noalias() = e.proxyFromSources * sources;
      }
    }
    setWeights(sCloud_, sValues, sWeights_);
  }

  // M2P: every leaf's patches gather the S-proxies of its V list.
  void m2p(RgbField& ys) const {
    gatherList(layout_.sorted, patchRows_, leaves(), sCloud_, sWeights_, vSources_, ys);
  }

  // P2L: every leaf's R-checks gather the patches of its V list.
  void p2l() {
    checkValues_.setZero(rCheckStack_.offsets.back(), 3);
    gatherList(rCheckCloud_, rCheckRows_, leaves(), layout_.sorted, patchWeights_, vSources_,
               checkValues_);
  }

  // M2L: every leaf's R-checks gather the S-proxies of its V list.
  void m2l() {
    checkValues_.setZero(rCheckStack_.offsets.back(), 3);
    gatherList(rCheckCloud_, rCheckRows_, leaves(), sCloud_, sWeights_, vSources_, checkValues_);
  }

  // R-fit: R-proxy values from the far field at the checks, Eq. (9); a box
  // whose checks are its own patches (exact) takes the far field as is.
  void localFromCheck(RgbField& ys) {
    RgbField rValues(rProxyStack_.offsets.back(), 3);
    const int boxes = layout_.boxes();
#pragma omp parallel for schedule(dynamic, 1)
    for (int b = 0; b < boxes; ++b) {
      const auto k = static_cast<size_t>(b);
      const auto& e = rExpansions_[k];
      const auto checks = checkValues_.middleRows(rCheckStack_.offsets[k], e.check.size());
      if (e.exact) {
        ys.middleRows(layout_.begin(b), checks.rows()) += checks;
      } else {
        rValues.middleRows(rProxyStack_.offsets[k], e.proxy.size()).noalias() =
            e.proxyFromCheck * checks;
      }
    }
    setWeights(rProxyCloud_, rValues, rWeights_);
  }

  // L2P: every leaf's patches gather its own R-proxies.
  void l2p(RgbField& ys) const {
    gatherList(layout_.sorted, patchRows_, inexactRLeaves_, rProxyCloud_, rWeights_,
               ownRProxies_, ys);
  }

  // Each list compiled against the cloud its pass reads
  void compileLists() {
    uSources_ = compileList(lists_.u, patchRows_);
    if (method_ == BoxMethod::PreFmmR && !directSum_) vSources_ = compileList(lists_.v, patchRows_);
    if (usesS()) vSources_ = compileList(lists_.v, sRows_);
  }

  bool usesS() const { return !directSum_ && method_ != BoxMethod::PreFmmR; }
  bool usesR() const { return !directSum_ && method_ != BoxMethod::PreFmmS; }

  BoxPatches boxPatches(int b) const {
    return {layout_.grid.centre(b), layout_.grid.halfWidth, layout_.boxSurface(b)};
  }

  void lap(const char* stage, Timer& timer) {
    stages_.push_back({stage, timer.seconds()});
    timer.restart();
  }
  void setupLap(const char* stage, Timer& timer) {
    setupStages_.push_back({stage, timer.seconds()});
    timer.restart();
  }

  void buildS() {
    const int boxes = layout_.boxes();
    sExpansions_.resize(static_cast<size_t>(boxes));
#pragma omp parallel for schedule(dynamic, 1)
    for (int b = 0; b < boxes; ++b) {
      sExpansions_[static_cast<size_t>(b)] =
          makeSExpansion(boxPatches(b), options_.surfaces, options_.fitCutoff);
    }
    std::vector<const Surface*> proxies;
    for (const auto& e : sExpansions_) {
      proxies.push_back(&e.proxy);
      if (e.exact) ++sExact_; else sFits_.push_back(e.fit);
    }
    sStack_ = stack(proxies);
    sRows_ = leafRows(tree_, sStack_.offsets);
    sCloud_ = toPointCloud<Real>(sStack_.all);
  }

  void buildR() {
    const int boxes = layout_.boxes();
    rExpansions_.resize(static_cast<size_t>(boxes));
#pragma omp parallel for schedule(dynamic, 1)
    for (int b = 0; b < boxes; ++b) {
      rExpansions_[static_cast<size_t>(b)] =
          makeRExpansion(boxPatches(b), options_.surfaces, options_.fitCutoff);
    }
    std::vector<const Surface*> checks, proxies;
    for (const auto& e : rExpansions_) {
      checks.push_back(&e.check);
      proxies.push_back(&e.proxy);
      if (e.exact) ++rExact_; else rFits_.push_back(e.fit);
    }
    rCheckStack_ = stack(checks);
    rProxyStack_ = stack(proxies);
    rCheckRows_ = leafRows(tree_, rCheckStack_.offsets);
    rCheckCloud_ = toPointCloud<Real>(rCheckStack_.all);
    rProxyCloud_ = toPointCloud<Real>(rProxyStack_.all);
    // L2P's list: each fitted leaf reads only its own proxies
    const NodeRows rProxyRows = leafRows(tree_, rProxyStack_.offsets);
    ownRProxies_.resize(static_cast<size_t>(tree_.nodes()));
    for (int b = 0; b < boxes; ++b) {
      if (rExpansions_[static_cast<size_t>(b)].exact) continue;
      const int node = tree_.leaves[static_cast<size_t>(b)];
      inexactRLeaves_.push_back(node);
      ownRProxies_[static_cast<size_t>(node)] = rangesOfNodes(std::span<const int>(&node, 1), rProxyRows);
    }
  }

  BoxMethod method_;
  BoxMethodOptions options_;
  BoxLayout<Real> layout_;
  double modelledCost_ = 0.0;
  bool directSum_ = false;  // K = 1: P2P alone
  BoxTree tree_;
  InteractionLists lists_;
  NodeRows patchRows_, sRows_, rCheckRows_;  // rows of each leaf in the stacked clouds
  // Per node, the source rows its list reaches in the cloud its pass reads:
  // U in the patches, V in the patches (P2L) or the S-proxies (M2P, M2L)
  std::vector<Ranges> uSources_, vSources_, ownRProxies_;
  std::vector<int> inexactRLeaves_;  // leaves with fitted R-proxies (L2P targets)
  RgbField checkValues_;             // far field at the R-checks, this apply
  std::vector<SExpansion> sExpansions_;
  std::vector<RExpansion> rExpansions_;
  std::vector<FitStats> sFits_, rFits_;
  Index sExact_ = 0, rExact_ = 0;
  Stacked sStack_, rCheckStack_, rProxyStack_;
  PointCloud<Real> sCloud_, rCheckCloud_, rProxyCloud_;
  SourceWeights<Real> patchWeights_, sWeights_, rWeights_;
  std::vector<StageTime> stages_, setupStages_;
  nlohmann::json farVisibility_;  // the far field's classes once occludeFarField ran
};

}  // namespace

std::unique_ptr<GatherOperator> makeBoxMethod(BoxMethod method, const Patches& patches,
                                              const BoxMethodOptions& options,
                                              Precision precision) {
  if (precision == Precision::Float) {
    return std::make_unique<BoxMethodOperator<float>>(method, patches, options);
  }
  return std::make_unique<BoxMethodOperator<double>>(method, patches, options);
}

}  // namespace radfmm
