#include "methods/mixed_order.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "kernel/form_factor.hpp"

namespace radfmm {

const char* mixedOrderName(MixedOrder order) {
  return order == MixedOrder::BreadthFirst ? "breadth-first" : "saved-work";
}

MixedOrder parseMixedOrder(const std::string& name) {
  for (MixedOrder o : {MixedOrder::BreadthFirst, MixedOrder::SavedWorkPerError}) {
    if (name == mixedOrderName(o)) return o;
  }
  throw InputError("--mixed-order: '" + name + "' is not one of breadth-first, saved-work");
}

ErrorEstimates mixedErrorEstimates(const NodeBoxes& boxes, int target, int source, const PairBounds& pair,
                                   double sourceWeight) {
  // The distance from the middle of T's centre box to S's box: a typical
  // receiver's, where the gap between the boxes is 0 for every pair of
  // neighbours, whatever their size
  const auto t = static_cast<size_t>(target), s = static_cast<size_t>(source);
  double gap2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double o = 0.5 * (boxes.lo[t][k] + boxes.hi[t][k]);
    const double g = std::max({boxes.lo[s][k] - o, o - boxes.hi[s][k], 0.0});
    gap2 += g * g;
  }
  gap2 = std::max(gap2, kCoincidentSquaredDistance<double>);
  const double cap = 1.0 / gap2, inv = cap * cap;
  const Interval& a = pair.a;
  const Interval& b = pair.b;
  const double absA = std::max(-a.lo, a.hi), absB = std::max(-b.lo, b.hi);
  const double facing = std::max(a.hi, 0.0) * std::max(b.hi, 0.0);
  const double clamped = std::max(std::max(-a.lo, 0.0) * absB, absA * std::max(-b.lo, 0.0));
  return {sourceWeight * std::min(facing * inv, cap), sourceWeight * std::min(clamped * inv, cap)};
}

std::vector<double> mixedPriorities(std::vector<MixedCandidate>& candidates, const BoxTree& tree) {
  // Children follow their parents in survey order: one pass from the end
  for (size_t k = candidates.size(); k-- > 0;) {
    const int p = candidates[k].parent;
    if (p >= 0) candidates[static_cast<size_t>(p)].work += candidates[k].work;
  }
  std::vector<double> priority(candidates.size());
  for (size_t k = 0; k < candidates.size(); ++k) {
    const MixedCandidate& c = candidates[k];
    const double receivers = static_cast<double>(tree.patchesIn(c.target));
    // Work saved per receiver over the error per receiver; an error
    // estimate of 0 (sources with w = 0) costs nothing: first
    const auto ratio = [&](double saved, double error) -> double {
      if (error > 0.0) return saved / (receivers * error);
      return saved > 0.0 ? INFINITY : -INFINITY;
    };
    double best = ratio(c.work, c.zeroError);
    if (smoothPays(c)) best = std::max(best, ratio(c.work - c.farCost, c.smoothError));
    priority[k] = best;
  }
  return priority;
}

namespace {

// As the traversal's chunks (dual_tree.cpp): 4096 pairs keep two threads
// busy, 2^21 rows bound each buffer to 32 MB
constexpr size_t kChunkPairs = 4096;
constexpr size_t kChunkRows = size_t(1) << 21;

void lap(double* stage, Timer& timer) {
  *stage += timer.seconds();
  timer.restart();
}

}  // namespace

MixedPlan planMixedPairs(MixedPairBudget& budget, const std::vector<MixedCandidate>& candidates,
                         const std::vector<double>& priorities, double* screenSeconds, double* checkSeconds,
                         double* admitSeconds) {
  const size_t n = candidates.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return priorities[x] > priorities[y]; });
  // Admitted, or an admitted pair above it: no longer a candidate. One with
  // admitted pairs below it still is: admitted, it absorbs them (their
  // budget stays spent, counted twice: the bound only loosens) and the
  // planned traversal never reaches them. Skipping it instead cost scene B
  // 7% more direct pairs at N = 1e5: its coarse pairs, last by priority,
  // fit after their finer descendants.
  enum : unsigned char { kAdmitted = 1 };
  std::vector<unsigned char> state(n, 0);
  const auto blocked = [&](size_t k) {
    if ((state[k] & kAdmitted) != 0) return true;
    for (int p = candidates[k].parent; p >= 0; p = candidates[static_cast<size_t>(p)].parent) {
      if ((state[static_cast<size_t>(p)] & kAdmitted) != 0) return true;
    }
    return false;
  };
  MixedPlan plan;
  std::vector<size_t> chunk, at, toCheck;
  std::vector<MixedPairBudget::Screen> screens;
  std::vector<MixedPairBudget::Errors> exact;
  std::vector<unsigned char> checked;
  std::vector<double> screenRows, checkRows;
  Timer timer;
  size_t next = 0;
  while (next < n) {
    chunk.clear();
    at.clear();
    size_t rows = 0;
    while (next < n && chunk.size() < kChunkPairs && rows < kChunkRows) {
      const size_t k = order[next++];
      // Nothing to save (a pair whose refinement is all zero pairs): the rest too
      if (!(priorities[k] > 0.0)) {
        next = n;
        break;
      }
      if (blocked(k)) continue;
      chunk.push_back(k);
      at.push_back(rows);
      rows += budget.errorRows(candidates[k].target);
    }
    if (screenRows.size() < rows) {
      screenRows.resize(rows);
      checkRows.resize(rows);
    }
    screens.assign(chunk.size(), {});
    exact.assign(chunk.size(), {});
    checked.assign(chunk.size(), 0);
    const auto count = static_cast<Index>(chunk.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (Index m = 0; m < count; ++m) {
      const auto u = static_cast<size_t>(m);
      const MixedCandidate& c = candidates[chunk[u]];
      screens[u] = budget.screen(c.target, c.source, smoothPays(c), screenRows.data() + at[u]);
    }
    lap(screenSeconds, timer);
    toCheck.clear();
    for (size_t m = 0; m < chunk.size(); ++m) {
      const MixedCandidate& c = candidates[chunk[m]];
      if (budget.reserveCheck(c.target, c.source, screens[m], smoothPays(c))) toCheck.push_back(m);
    }
    lap(admitSeconds, timer);
    const auto checks = static_cast<Index>(toCheck.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (Index q = 0; q < checks; ++q) {
      const size_t m = toCheck[static_cast<size_t>(q)];
      const MixedCandidate& c = candidates[chunk[m]];
      exact[m] = budget.check(c.target, c.source, checkRows.data() + at[m]);
      checked[m] = 1;
    }
    lap(checkSeconds, timer);
    for (size_t m = 0; m < chunk.size(); ++m) {
      const size_t k = chunk[m];
      if (blocked(k)) continue;  // an ancestor admitted earlier in this chunk
      const MixedCandidate& c = candidates[k];
      const auto treatment = budget.admit(c.target, c.source, screens[m], checked[m] ? &exact[m] : nullptr,
                                          smoothPays(c), priorities[k]);
      if (treatment == MixedPairBudget::Treatment::Refine) continue;
      state[k] |= kAdmitted;
      plan.emplace(pairKey(c.target, c.source), treatment);
    }
    lap(admitSeconds, timer);
  }
  return plan;
}

}  // namespace radfmm
