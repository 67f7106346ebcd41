// The visibility correction's matrix C (visibility_correction.hpp): its
// rays pair by pair, over every facing pair or over a fast method's pair
// blocks, its entries -(1 - V) F in compressed rows under a memory budget,
// its product, and its rows for a sampled reference.

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "core/error.hpp"
#include "core/physical_memory.hpp"
#include "core/timer.hpp"
#include "kernel/form_factor.hpp"
#include "methods/near_field_correction.hpp"
#include "methods/near_rule.hpp"
#include "methods/visibility_correction.hpp"
#include "methods/visibility_pair_view.hpp"
#include "visibility/pair_visibility.hpp"

namespace radfmm {

namespace {

// F_ij of the run's rule (the form factor is dimensionless): Eq. (2) with
// the point rule; with polygon the pair's own rule of methods/near_rule.hpp
// in the kernel frame, as the operator composes it, so that a hidden pair's
// -(1 - V) F removes exactly what the operator adds (up to float against
// double).
class RuleFormFactor {
 public:
  RuleFormFactor(const PatchView& v, const FormFactorOptions& options)
      : v_(v), rule_(options.rule), frame_(kernelFrame(v.p)), near_(options) {}

  double operator()(Index i, Index j) const {
    double ci[3], ni[3], cj[3], nj[3];
    v_.centre(i, ci);
    v_.normal(i, ni);
    v_.centre(j, cj);
    v_.normal(j, nj);
    if (rule_ == FormFactorRule::Point) return pointFormFactor(ci, ni, cj, nj, v_.p.area(j));
    // Exact or not as the exact correction's search decides it, in world
    // coordinates (near_field_correction.cpp): the kernel frame's rounding
    // would move some pairs on the radius (a regular grid's under
    // --polygon-threshold 4) to the other side
    const Vec3 world = v_.p.centre.row(i).transpose();
    const double reach = near_.radii.exact * v_.size(j);
    const bool exactPair = (v_.p.centre.row(j).transpose() - world).squaredNorm() < reach * reach;
    const double inv = 1.0 / frame_.scale;
    double tj[9];
    v_.vertices(j, tj);
    for (int m = 0; m < 9; ++m) tj[m] = (tj[m] - frame_.origin[m % 3]) * inv;
    for (int d = 0; d < 3; ++d) {
      ci[d] = (ci[d] - frame_.origin[d]) * inv;
      cj[d] = (cj[d] - frame_.origin[d]) * inv;
    }
    return near_.formFactor(ci, ni, tj, cj, nj, v_.p.area(j) * inv * inv, v_.size(j) * inv,
                            exactPair);
  }

 private:
  const PatchView& v_;
  FormFactorRule rule_;
  KernelFrame frame_;
  NearRule near_;
};

// Per patch, the patches of its group pairs that need rays (a fast
// method's near field and refined far field, the culled group pairs left
// out): partner groups of each group, both ways, with the directions the
// method sums pair by pair (kRowReceives: a patch of the group gathers the
// partner's patches; kPartnerReceives: the partner's gather the group's).
constexpr std::uint8_t kRowReceives = 1, kPartnerReceives = 2;

struct BlockPartners {
  std::vector<int> groupOf;  // #N, -1 outside every group named by a pair
  std::vector<std::vector<std::pair<int, std::uint8_t>>> partners;  // per group, by partner
  long long pairs = 0, culled = 0;
};

BlockPartners blockPartners(const BlockPairSource& source, Index n) {
  BlockPartners out;
  const FarFieldClassifier& c = *source.classifier;
  const auto& pairs = source.blocks->pairs;
  std::vector<std::uint8_t> culled(pairs.size());
  const auto count = static_cast<Index>(pairs.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (Index k = 0; k < count; ++k) {
    const auto [a, b] = pairs[static_cast<std::size_t>(k)];
    culled[static_cast<std::size_t>(k)] = c.culled(a, b) ? 1 : 0;
  }
  out.partners.resize(static_cast<std::size_t>(c.groups()));
  const std::uint8_t forward = source.blocks->directed ? kRowReceives : kRowReceives | kPartnerReceives;
  const std::uint8_t backward = source.blocks->directed ? kPartnerReceives : kRowReceives | kPartnerReceives;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    ++out.pairs;
    if (culled[k]) {
      ++out.culled;
      continue;
    }
    const auto [a, b] = pairs[k];
    if (a == b) {  // both ends in the group: both directions
      out.partners[static_cast<std::size_t>(a)].emplace_back(b, kRowReceives | kPartnerReceives);
      continue;
    }
    out.partners[static_cast<std::size_t>(a)].emplace_back(b, forward);
    out.partners[static_cast<std::size_t>(b)].emplace_back(a, backward);
  }
  // One entry per partner, its directions merged ((a, b) and (b, a) directed)
  for (auto& p : out.partners) {
    std::sort(p.begin(), p.end());
    std::size_t kept = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (kept > 0 && p[kept - 1].first == p[k].first) {
        p[kept - 1].second |= p[k].second;
      } else {
        p[kept++] = p[k];
      }
    }
    p.resize(kept);
  }
  // Patches to groups: those of the groups the pairs name, disjoint
  out.groupOf.assign(static_cast<std::size_t>(n), -1);
  for (int g = 0; g < c.groups(); ++g) {
    if (out.partners[static_cast<std::size_t>(g)].empty()) continue;
    for (Index i : c.group(g)) {
      int& of = out.groupOf[static_cast<std::size_t>(i)];
      if (of >= 0) throw std::logic_error("visibility: the groups of a method's pair blocks overlap");
      of = g;
    }
  }
  return out;
}

}  // namespace

void CorrectionRows::addProduct(const RgbField& x, RgbField& y) const {
  const Index n = static_cast<Index>(start.size()) - 1;
  // x by rows, so that an entry reads its three channels from one cache line
  std::vector<double> xr(static_cast<std::size_t>(3 * n));
  for (Index j = 0; j < n; ++j) {
    for (int c = 0; c < 3; ++c) xr[static_cast<std::size_t>(3 * j + c)] = x(j, c);
  }
#pragma omp parallel for schedule(dynamic, 64)
  for (Index i = 0; i < n; ++i) {
    double r = 0.0, g = 0.0, b = 0.0;
    for (std::int64_t e = start[static_cast<std::size_t>(i)];
         e < start[static_cast<std::size_t>(i) + 1]; ++e) {
      const double v = value[static_cast<std::size_t>(e)];
      const double* xj = &xr[static_cast<std::size_t>(3 * column[static_cast<std::size_t>(e)])];
      r += v * xj[0];
      g += v * xj[1];
      b += v * xj[2];
    }
    y(i, 0) += r;
    y(i, 1) += g;
    y(i, 2) += b;
  }
}

VisibilityCorrection makeVisibilityCorrection(const Patches& patches,
                                              const FormFactorOptions& formFactor, int samples,
                                              const OcclusionAudit* audit,
                                              const BlockPairSource* source, double memoryBytes) {
  Timer timer;
  VisibilityCorrection out;
  const Index n = patches.size();
  std::optional<OcclusionScene> ownScene;
  const OcclusionScene& scene = source ? source->classifier->scene() : ownScene.emplace(patches);
  const PairVisibility visibility(patches, scene, samples);
  const PatchView view{patches, triangleSizes(patches)};
  const RuleFormFactor ruleFormFactor(view, formFactor);
  const FormFactorRule rule = formFactor.rule;
  int shapes = 0;
  for (int s : patches.shape) shapes = std::max(shapes, s + 1);

  // Rays: V for the pairs {i, j > i} of each row i, kept where V < 1
  struct Occluded {
    int j;
    std::uint8_t open;   // unoccluded segments, < k <= 256 (kept only where V < 1): V = open / k
    std::uint8_t sides;  // kRowReceives: C_ij is added; kPartnerReceives: C_ji is
  };
  std::vector<std::vector<Occluded>> upper(static_cast<std::size_t>(n));
  std::vector<std::vector<long long>> byShapes(static_cast<std::size_t>(omp_get_max_threads()),
                                               std::vector<long long>(shapes * shapes, 0));
  long long rays = 0, tested = 0, partial = 0, hidden = 0;
  const BlockPartners blocks = source ? blockPartners(*source, n) : BlockPartners{};
  // The memory guard: stop every thread once the occluded pairs exceed it
  const double budget =
      memoryBytes > 0.0 ? memoryBytes : kVisibilityMemoryShare * physicalMemoryBytes();
  std::atomic<long long> occludedSoFar{0};
  std::atomic<bool> overBudget{false};
#pragma omp parallel reduction(+ : rays, tested, partial, hidden)
  {
    auto& counts = byShapes[static_cast<std::size_t>(omp_get_thread_num())];
    std::vector<SegmentQuery> queries;
    std::vector<Index> partners;
    std::vector<std::uint8_t> hit, sides;
#pragma omp for schedule(dynamic, 8)
    for (Index i = 0; i < n; ++i) {
      if (overBudget.load(std::memory_order_relaxed)) continue;
      queries.clear();
      partners.clear();
      sides.clear();
      const int si = patches.shape[static_cast<std::size_t>(i)];
      const auto consider = [&](Index j, std::uint8_t side) {
        const int sj = patches.shape[static_cast<std::size_t>(j)];
        if (audit && !audit->needs(si, sj)) return;
        if (!mayExchange(view, rule, i, j) && !mayExchange(view, rule, j, i)) return;
        partners.push_back(j);
        sides.push_back(side);
        visibility.appendQueries(i, j, queries);
      };
      if (!source) {
        for (Index j = i + 1; j < n; ++j) consider(j, kRowReceives | kPartnerReceives);
      } else if (const int g = blocks.groupOf[static_cast<std::size_t>(i)]; g >= 0) {
        for (const auto& [h, side] : blocks.partners[static_cast<std::size_t>(g)]) {
          for (Index j : source->classifier->group(h)) {
            if (j > i) consider(j, side);
          }
        }
      }
      hit.resize(queries.size());
      scene.occluded(queries, hit);
      rays += static_cast<long long>(queries.size());
      tested += static_cast<long long>(partners.size());
      auto& row = upper[static_cast<std::size_t>(i)];
      for (std::size_t m = 0; m < partners.size(); ++m) {
        const double v = visibility.fraction(hit.data() + m * static_cast<std::size_t>(samples));
        if (v >= 1.0) continue;
        (v > 0.0 ? partial : hidden) += 1;
        const Index j = partners[m];
        const int sj = patches.shape[static_cast<std::size_t>(j)];
        ++counts[static_cast<std::size_t>(std::min(si, sj) * shapes + std::max(si, sj))];
        row.push_back({static_cast<int>(j), static_cast<std::uint8_t>(std::lround(v * samples)), sides[m]});
      }
      // A group's patches need not be in id order: keep each row ascending
      if (source) {
        std::sort(row.begin(), row.end(), [](const Occluded& a, const Occluded& b) { return a.j < b.j; });
      }
      const long long so = occludedSoFar += static_cast<long long>(row.size());
      if (static_cast<double>(so) * kCorrectionBytesPerPair > budget) overBudget = true;
    }
  }
  if (overBudget) {
    throw InputError(fmt::format(
        "--visibility-memory: the occluded pairs' V values would need more than {:.2f} GiB "
        "(over {} pairs found before stopping); raise --visibility-memory (GiB), lower "
        "--visibility-samples, or use a box method (its far field stores no per-pair V)",
        budget / (1 << 30), occludedSoFar.load()));
  }

  // C in compressed rows: row i holds (i, j) of its own list and (i, j < i)
  // of row j's lists; the columns of a row come out in increasing order
  CorrectionRows& c = out.c;
  c.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Index i = 0; i < n; ++i) {
    for (const Occluded& o : upper[static_cast<std::size_t>(i)]) {
      if (o.sides & kRowReceives) ++c.start[static_cast<std::size_t>(i) + 1];
      if (o.sides & kPartnerReceives) ++c.start[static_cast<std::size_t>(o.j) + 1];
    }
  }
  for (Index i = 0; i < n; ++i) c.start[static_cast<std::size_t>(i) + 1] += c.start[static_cast<std::size_t>(i)];
  c.column.resize(static_cast<std::size_t>(c.start.back()));
  c.value.resize(c.column.size());
  std::vector<std::uint8_t> open(c.column.size());
  std::vector<std::int64_t> fill(c.start.begin(), c.start.end() - 1);
  for (Index j = 0; j < n; ++j) {  // the transposed entries first: their columns j < i
    for (const Occluded& o : upper[static_cast<std::size_t>(j)]) {
      if (!(o.sides & kPartnerReceives)) continue;
      const auto e = static_cast<std::size_t>(fill[static_cast<std::size_t>(o.j)]++);
      c.column[e] = static_cast<int>(j);
      open[e] = o.open;
    }
  }
  for (Index i = 0; i < n; ++i) {
    for (const Occluded& o : upper[static_cast<std::size_t>(i)]) {
      if (!(o.sides & kRowReceives)) continue;
      const auto e = static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++);
      c.column[e] = o.j;
      open[e] = o.open;
    }
  }
  upper = {};
  // C_ij = -(1 - V_ij) F_ij, each row on its own thread
#pragma omp parallel for schedule(dynamic, 16)
  for (Index i = 0; i < n; ++i) {
    for (std::int64_t e = c.start[static_cast<std::size_t>(i)];
         e < c.start[static_cast<std::size_t>(i) + 1]; ++e) {
      const auto k = static_cast<std::size_t>(e);
      const double v = static_cast<double>(open[k]) / samples;  // as PairVisibility::fraction
      c.value[k] = -(1.0 - v) * ruleFormFactor(i, c.column[k]);
    }
  }

  out.shapes = shapes;
  out.occludedByShapes.assign(static_cast<std::size_t>(shapes * shapes), 0);
  for (const auto& counts : byShapes) {
    for (std::size_t k = 0; k < counts.size(); ++k) out.occludedByShapes[k] += counts[k];
  }
  out.rays = rays;
  out.pairsTested = tested;
  out.pairsPartial = partial;
  out.pairsHidden = hidden;
  out.blockPairs = blocks.pairs;
  out.blockPairsCulled = blocks.culled;
  out.seconds = timer.seconds();
  return out;
}

RgbField correctionAtRows(const Patches& patches, const FormFactorOptions& formFactor, int samples,
                          const OcclusionAudit* audit, const std::vector<Index>& rows,
                          const RgbField& x) {
  const OcclusionScene scene(patches);
  const PairVisibility visibility(patches, scene, samples);
  const PatchView view{patches, triangleSizes(patches)};
  const RuleFormFactor ruleFormFactor(view, formFactor);
  const Index n = patches.size();
  const auto count = static_cast<Index>(rows.size());
  RgbField out = RgbField::Zero(count, 3);
#pragma omp parallel
  {
    std::vector<SegmentQuery> queries;
    std::vector<Index> partners;
    std::vector<std::uint8_t> hit;
#pragma omp for schedule(dynamic, 1)
    for (Index r = 0; r < count; ++r) {
      const Index i = rows[static_cast<std::size_t>(r)];
      const int si = patches.shape[static_cast<std::size_t>(i)];
      queries.clear();
      partners.clear();
      for (Index j = 0; j < n; ++j) {
        if (j == i || (audit && !audit->needs(si, patches.shape[static_cast<std::size_t>(j)]))) continue;
        if (!mayExchange(view, formFactor.rule, i, j) && !mayExchange(view, formFactor.rule, j, i)) continue;
        partners.push_back(j);
        visibility.appendQueries(std::min(i, j), std::max(i, j), queries);
      }
      hit.resize(queries.size());
      scene.occluded(queries, hit);
      for (std::size_t m = 0; m < partners.size(); ++m) {
        const double v = visibility.fraction(hit.data() + m * static_cast<std::size_t>(samples));
        if (v >= 1.0) continue;
        const Index j = partners[m];
        out.row(r) -= (1.0 - v) * ruleFormFactor(i, j) * x.row(j);
      }
    }
  }
  return out;
}

}  // namespace radfmm
