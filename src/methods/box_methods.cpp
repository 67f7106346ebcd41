#include "methods/box_methods.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "methods/box_count_rule.hpp"
#include "methods/box_layout.hpp"
#include "methods/expansions.hpp"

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

// Adds the gather of `sources` over `ranges` at every receiver of `receivers`
// in [r0, r1) to out.row(r).
template <typename Real, typename Out>
void gatherInto(const PointCloud<Real>& receivers, Index r0, Index r1,
                const PointCloud<Real>& sources, const SourceWeights<Real>& w,
                const Ranges& ranges, Out&& out) {
  for (Index r = r0; r < r1; ++r) {
    const auto i = static_cast<size_t>(r);
    double acc[3] = {0, 0, 0};
    for (const auto& [j0, j1] : ranges) {
      Real part[3];
      p2pGather(receivers.x[i], receivers.y[i], receivers.z[i], receivers.nx[i], receivers.ny[i],
                receivers.nz[i], sources, w, j0, j1, part);
      acc[0] += part[0];
      acc[1] += part[1];
      acc[2] += part[2];
    }
    out(r, 0) += acc[0];
    out(r, 1) += acc[1];
    out(r, 2) += acc[2];
  }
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
class BoxMethodOperator final : public GatherOperator {
 public:
  BoxMethodOperator(BoxMethod method, const Patches& patches, const BoxMethodOptions& options)
      : method_(method), options_(options) {
    validate(options_.surfaces);
    if (options_.boxes < 0) throw InputError("--boxes must be >= 1 (0: chosen from N)");
    if (!(options_.fitCutoff >= 0.0) || !(options_.fitCutoff < 1.0)) {
      throw InputError("--fit-cutoff must be in [0, 1)");
    }
    // Boxes: K from the cost model unless given
    int k = options_.boxes;
    if (k == 0) {
      layout_ = makeBoxLayout<Real>(patches, 1);
      const BoxCountChoice choice =
          chooseBoxCount(method_, layout_.sortedSurface.centre, options_.surfaces);
      k = choice.k;
      modelledCost_ = choice.cost;
    }
    layout_ = makeBoxLayout<Real>(patches, k);
    if (options_.boxes != 0) modelledCost_ = applyCost(method_, layout_.grid, options_.surfaces);
    // One box: every pair is near, the apply is the direct sum and no
    // expansion is built (the cost model picks K = 1 where it predicts that
    // every K > 1 costs more than the direct sum).
    directSum_ = layout_.grid.k == 1;
    const int boxes = layout_.boxes();
    nearRanges_.resize(static_cast<size_t>(boxes));
    for (int b = 0; b < boxes; ++b) {
      nearRanges_[static_cast<size_t>(b)] = rangesOf(layout_.grid.begin, near(b));
    }
    if (usesS()) buildS();
    if (usesR()) buildR();
    // Far sources of each box: far patches (pre-FMM R) or far S-proxies (M2P, M2L)
    const std::vector<Index>& farOffsets =
        method_ == BoxMethod::PreFmmR || directSum_ ? layout_.grid.begin : sStack_.offsets;
    farRanges_.resize(static_cast<size_t>(boxes));
    for (int b = 0; b < boxes; ++b) {
      farRanges_[static_cast<size_t>(b)] = rangesExcept(farOffsets, near(b));
    }
  }

  std::string name() const override { return boxMethodName(method_); }

  void apply(const RgbField& x, RgbField& y) override {
    stages_.clear();
    const Index n = layout_.sorted.size();
    const int boxes = layout_.boxes();
    Timer timer;

    // Values in box order, and their source weights
    RgbField xs(n, 3);
    for (Index r = 0; r < n; ++r) xs.row(r) = x.row(layout_.grid.order[static_cast<size_t>(r)]);
    setWeights(layout_.sorted, xs, patchWeights_);
    RgbField ys = RgbField::Zero(n, 3);

    // P2P: the near field, patch to patch
#pragma omp parallel for schedule(dynamic, 1)
    for (int b = 0; b < boxes; ++b) {
      gatherInto(layout_.sorted, layout_.begin(b), layout_.end(b), layout_.sorted, patchWeights_,
                 nearRanges_[static_cast<size_t>(b)], ys);
    }
    lap("P2P", timer);

    if (usesS()) {
      // P2M: proxy values of every box's S-expansion
      RgbField sValues(sStack_.offsets.back(), 3);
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
      lap("P2M", timer);
    }

    if (usesS() && method_ == BoxMethod::PreFmmS) {
      // M2P: receivers gather the S-proxies of every far box
#pragma omp parallel for schedule(dynamic, 1)
      for (int b = 0; b < boxes; ++b) {
        gatherInto(layout_.sorted, layout_.begin(b), layout_.end(b), sCloud_, sWeights_,
                   farRanges_[static_cast<size_t>(b)], ys);
      }
      lap("M2P", timer);
    }

    if (usesR()) {
      // P2L (pre-FMM R: far patches) or M2L (SLFMM: far S-proxies) at the R-checks
      RgbField checkValues = RgbField::Zero(rCheckStack_.offsets.back(), 3);
      const bool fromPatches = method_ == BoxMethod::PreFmmR;
#pragma omp parallel for schedule(dynamic, 1)
      for (int b = 0; b < boxes; ++b) {
        const auto k = static_cast<size_t>(b);
        gatherInto(rCheckCloud_, rCheckStack_.offsets[k], rCheckStack_.offsets[k + 1],
                   fromPatches ? layout_.sorted : sCloud_,
                   fromPatches ? patchWeights_ : sWeights_, farRanges_[k], checkValues);
      }
      lap(fromPatches ? "P2L" : "M2L", timer);

      // R-fit: proxy values from the far field at the checks; exact boxes take it as is
      RgbField rValues(rProxyStack_.offsets.back(), 3);
#pragma omp parallel for schedule(dynamic, 1)
      for (int b = 0; b < boxes; ++b) {
        const auto k = static_cast<size_t>(b);
        const auto& e = rExpansions_[k];
        const auto checks =
            checkValues.middleRows(rCheckStack_.offsets[k], e.check.size());
        if (e.exact) {
          ys.middleRows(layout_.begin(b), checks.rows()) += checks;
        } else {
          rValues.middleRows(rProxyStack_.offsets[k], e.proxy.size()).noalias() =
              e.proxyFromCheck * checks;
        }
      }
      setWeights(rProxyCloud_, rValues, rWeights_);
      lap("R-fit", timer);

      // L2P: receivers gather their box's R-proxies
#pragma omp parallel for schedule(dynamic, 1)
      for (int b = 0; b < boxes; ++b) {
        const auto k = static_cast<size_t>(b);
        if (rExpansions_[k].exact) continue;
        gatherInto(layout_.sorted, layout_.begin(b), layout_.end(b), rProxyCloud_, rWeights_,
                   {{rProxyStack_.offsets[k], rProxyStack_.offsets[k + 1]}}, ys);
      }
      lap("L2P", timer);
    }

    // Back to patch id order
    y.resize(n, 3);
    for (Index r = 0; r < n; ++r) y.row(layout_.grid.order[static_cast<size_t>(r)]) = ys.row(r);
  }

  std::vector<StageTime> lastApplyStages() const override { return stages_; }

  std::size_t setupBytes() const override {
    std::size_t bytes = layout_.sorted.bytes() + sCloud_.bytes() + rCheckCloud_.bytes() +
                        rProxyCloud_.bytes();
    for (const auto& e : sExpansions_) bytes += sizeof(double) * e.proxyFromSources.size();
    for (const auto& e : rExpansions_) bytes += sizeof(double) * e.proxyFromCheck.size();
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
  bool usesS() const { return !directSum_ && method_ != BoxMethod::PreFmmR; }
  bool usesR() const { return !directSum_ && method_ != BoxMethod::PreFmmS; }
  const std::vector<int>& near(int b) const { return layout_.grid.near[static_cast<size_t>(b)]; }

  BoxPatches boxPatches(int b) const {
    return {layout_.grid.centre(b), layout_.grid.halfWidth, layout_.boxSurface(b)};
  }

  void lap(const char* stage, Timer& timer) {
    stages_.push_back({stage, timer.seconds()});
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
    rCheckCloud_ = toPointCloud<Real>(rCheckStack_.all);
    rProxyCloud_ = toPointCloud<Real>(rProxyStack_.all);
  }

  BoxMethod method_;
  BoxMethodOptions options_;
  BoxLayout<Real> layout_;
  double modelledCost_ = 0.0;
  bool directSum_ = false;
  std::vector<Ranges> nearRanges_, farRanges_;
  std::vector<SExpansion> sExpansions_;
  std::vector<RExpansion> rExpansions_;
  std::vector<FitStats> sFits_, rFits_;
  Index sExact_ = 0, rExact_ = 0;
  Stacked sStack_, rCheckStack_, rProxyStack_;
  PointCloud<Real> sCloud_, rCheckCloud_, rProxyCloud_;
  SourceWeights<Real> patchWeights_, sWeights_, rWeights_;
  std::vector<StageTime> stages_;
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
