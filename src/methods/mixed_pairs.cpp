#include "methods/mixed_pairs.hpp"

#include <algorithm>
#include <cmath>

#include "kernel/form_factor.hpp"

namespace radfmm {

std::vector<double> radiosityBounds(const Patches& patches) {
  const Index n = patches.size();
  // The power balance: mean emission over (1 - mean reflectance), per area
  double area = 0.0, power = 0.0, reflected = 0.0;
  for (Index i = 0; i < n; ++i) {
    area += patches.area(i);
    power += patches.area(i) * patches.emission.row(i).maxCoeff();
    reflected += patches.area(i) * patches.rho.row(i).maxCoeff();
  }
  std::vector<double> w(static_cast<size_t>(n), 1.0);
  if (!(power > 0.0) || !(area > 0.0)) return w;
  const double irradiance = (power / area) / (1.0 - reflected / area);
  for (Index i = 0; i < n; ++i) {
    w[static_cast<size_t>(i)] = (patches.emission.row(i).array() + patches.rho.row(i).array() * irradiance).maxCoeff();
  }
  return w;
}

std::vector<double> mixedPairWeights(const Patches& patches, double bound) {
  return bound > 0.0 ? std::vector<double>(static_cast<size_t>(patches.size()), bound)
                     : radiosityBounds(patches);
}

MixedPairBudget::MixedPairBudget(const BoxTree& tree, const NodeBoxes& boxes, RowPatches rows,
                                 std::vector<double> weights, double tolerance, double maxCheckPairs,
                                 double maxCheckedPairs)
    : tree_(tree), boxes_(&boxes), rows_(std::move(rows)), weights_(std::move(weights)),
      tolerance_(tolerance), maxCheckPairs_(maxCheckPairs), maxCheckedPairs_(maxCheckedPairs),
      spent_(weights_.size(), 0.0) {
  // Prefix sums over rows: a node's rows are contiguous, so its sums are differences
  weightPrefix_.assign(weights_.size() + 1, 0.0);
  areaPrefix_.assign(weights_.size() + 1, 0.0);
  for (size_t r = 0; r < weights_.size(); ++r) {
    weightPrefix_[r + 1] = weightPrefix_[r] + weights_[r] * rows_.areaOverPi[r];
    areaPrefix_[r + 1] = areaPrefix_[r] + rows_.areaOverPi[r];
  }
  // The screen's bound on the moment terms, per source node
  if (!rows_.moment[0].empty()) {
    traceMax_.assign(static_cast<size_t>(tree_.nodes()), 0.0);
    for (int node = 0; node < tree_.nodes(); ++node) {
      const auto u = static_cast<size_t>(node);
      double& m = traceMax_[u];
      for (Index r = tree_.patchBegin[u]; r < tree_.patchEnd[u]; ++r) {
        const auto k = static_cast<size_t>(r);
        m = std::max(m, rows_.moment[0][k] + rows_.moment[3][k] + rows_.moment[5][k]);
      }
    }
  }
}

bool MixedPairBudget::checkable(int target, int source) const {
  return tolerance_ > 0.0 &&
         static_cast<double>(tree_.patchesIn(target)) * static_cast<double>(tree_.patchesIn(source)) <= maxCheckPairs_;
}

std::array<double, 4> MixedPairBudget::receiverErrors(Index i, Index j0, Index j1) const {
  return rows_.moment[0].empty() ? receiverErrorsOf<false>(i, j0, j1) : receiverErrorsOf<true>(i, j0, j1);
}

template <bool Moments>
std::array<double, 4> MixedPairBudget::receiverErrorsOf(Index i, Index j0, Index j1) const {
  const double* __restrict x = rows_.x.data();
  const double* __restrict y = rows_.y.data();
  const double* __restrict z = rows_.z.data();
  const double* __restrict nx = rows_.nx.data();
  const double* __restrict ny = rows_.ny.data();
  const double* __restrict nz = rows_.nz.data();
  const double* __restrict ap = rows_.areaOverPi.data();
  const double* __restrict w = weights_.data();
  // The moments, read only when Moments
  const double* __restrict mxx = rows_.moment[0].data();
  const double* __restrict mxy = rows_.moment[1].data();
  const double* __restrict mxz = rows_.moment[2].data();
  const double* __restrict myy = rows_.moment[3].data();
  const double* __restrict myz = rows_.moment[4].data();
  const double* __restrict mzz = rows_.moment[5].data();
  const auto u = static_cast<size_t>(i);
  const double xi = x[u], yi = y[u], zi = z[u], nxi = nx[u], nyi = ny[u], nzi = nz[u];
  // The clamped kernel (the zero model's error) and the clamped side of the
  // unclamped kernel (the smooth model's), weighted by w_j and not
  double zw = 0, sw = 0, zu = 0, su = 0;
#pragma omp simd reduction(+ : zw, sw, zu, su)
  for (Index j = j0; j < j1; ++j) {
    const double dx = x[j] - xi, dy = y[j] - yi, dz = z[j] - zi;
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double a = nxi * dx + nyi * dy + nzi * dz;
    const double b = -(nx[j] * dx + ny[j] * dy + nz[j] * dz);
    const double inv = r2 > kCoincidentSquaredDistance<double> ? 1.0 / (r2 * r2) : 0.0;
    double ab = a * b;
    if constexpr (Moments) {
      // The unclamped moment term (the far field's), in the kernel's units
      // times r^4: 1/2 H : M = b / r^6 (a (12 d.M.d / r^2 - 2 tr M) - 4 n_i.M.d)
      const double px = mxx[j] * dx + mxy[j] * dy + mxz[j] * dz;
      const double py = mxy[j] * dx + myy[j] * dy + myz[j] * dz;
      const double pz = mxz[j] * dx + myz[j] * dy + mzz[j] * dz;
      const double dmd = dx * px + dy * py + dz * pz, nmd = nxi * px + nyi * py + nzi * pz;
      const double inv2 = r2 > kCoincidentSquaredDistance<double> ? 1.0 / r2 : 0.0;
      ab += b * inv2 * (a * (12.0 * dmd * inv2 - 2.0 * (mxx[j] + myy[j] + mzz[j])) - 4.0 * nmd);
    }
    // One product, assigned to one side: no difference of two roundings
    // (a contracted multiply-add would leave 1e-16 of F on the smooth side)
    const double kernel = (ab < 0.0 ? -ab : ab) * inv * ap[j];
    const bool both = a > 0.0 && b > 0.0;
    const double facing = both ? kernel : 0.0;
    const double clamped = both ? 0.0 : kernel;
    zu += facing;
    su += clamped;
    zw += facing * w[j];
    sw += clamped * w[j];
  }
  return {zw, sw, zu, su};
}

MixedPairBudget::Errors MixedPairBudget::check(int target, int source, double* storage) const {
  const auto t = static_cast<size_t>(target), s = static_cast<size_t>(source);
  const Index i0 = tree_.patchBegin[t], i1 = tree_.patchEnd[t];
  const Index j0 = tree_.patchBegin[s], j1 = tree_.patchEnd[s];
  double* zero = storage;
  double* smooth = storage + (i1 - i0);
  Errors e;
  e.zero = zero;
  e.smooth = smooth;
  e.rows = i1 - i0;
  for (Index i = i0; i < i1; ++i) {
    const auto [zw, sw, zu, su] = receiverErrors(i, j0, j1);
    zero[i - i0] = zw;
    smooth[i - i0] = sw;
    e.zeroUnit = std::max(e.zeroUnit, zu);
    e.smoothUnit = std::max(e.smoothUnit, su);
  }
  return e;
}

namespace {

// |n| = 1 to rounding: the margins on the cosines' upper and lower bounds
constexpr double kBoundMargin = 1.0 + 1e-9;
constexpr double kLowerMargin = 1.0 - 1e-9;

// Receivers per block of the screen, between its tests for an early end:
// two AVX-512 vectors of doubles
constexpr Index kScreenBlock = 16;

}  // namespace

MixedPairBudget::Screen MixedPairBudget::screen(int target, int source, bool smoothAllowed, double* storage,
                                                const PairBounds& pair) const {
  const auto t = static_cast<size_t>(target), s = static_cast<size_t>(source);
  const Index i0 = tree_.patchBegin[t], i1 = tree_.patchEnd[t];
  const Index j0 = tree_.patchBegin[s], j1 = tree_.patchEnd[s];
  const NodeBoxes& boxes = *boxes_;
  const double weight = weightPrefix_[static_cast<size_t>(j1)] - weightPrefix_[static_cast<size_t>(j0)];
  const double area = areaPrefix_[static_cast<size_t>(j1)] - areaPrefix_[static_cast<size_t>(j0)];
  Screen sc;
  Errors& e = sc.bound;
  const Index rows = i1 - i0;
  e.zero = storage;
  e.smooth = storage + rows;
  e.rows = rows;
  // Per receiver i: a = n_i.d over d = c_j - c_i in S's centre box (exact
  // for a box); b = n_j.(c_i - c_j) = n_j.(c_i - o) - e_j over S's normal
  // box and e range (admissibility.hpp), intersected with the pair's own
  // bound on b (box, cone and own-normal, over all of T); r in [r_lo, r_hi],
  // the least and largest distances to the box. Per unit A_j / pi:
  //   dropped  F_ij <= a+ b+ / r_lo^4; at least a_lo b_lo / r_hi^4 when
  //            every pair faces i (a_lo > 0, b_lo > 0)
  //   smooth   the clamped side, nonzero only where a <= 0 or b <= 0, at
  //            most max(max(0, -a_lo) |b|, |a| max(0, -b_lo)) / r_lo^4; at
  //            least min |a| min |b| / r_hi^4 when no pair faces i
  // and both at most 1 / r_lo^2 (|a|, |b| <= r). A receiver whose lower
  // bound has no room rejects the model as its exact sum would. One pass,
  // no libm call: it vectorises.
  // The exact sums' a and b near 0 may round to the other sign: the
  // intervals are widened by 1e-12 |d|max (their rounding is 1e-16 |d|).
  const double pad = 1e-12 * pair.dMax;
  const Interval pairB = pair.b;
  const double lo0 = boxes.lo[s][0], lo1 = boxes.lo[s][1], lo2 = boxes.lo[s][2];
  const double hi0 = boxes.hi[s][0], hi1 = boxes.hi[s][1], hi2 = boxes.hi[s][2];
  const double nlo0 = boxes.nlo[s][0], nlo1 = boxes.nlo[s][1], nlo2 = boxes.nlo[s][2];
  const double nhi0 = boxes.nhi[s][0], nhi1 = boxes.nhi[s][1], nhi2 = boxes.nhi[s][2];
  const double o0 = 0.5 * (lo0 + hi0), o1 = 0.5 * (lo1 + hi1), o2 = 0.5 * (lo2 + hi2);
  const double eLo = boxes.eLo[s], eHi = boxes.eHi[s];
  const double traceS = traceMax_.empty() ? 0.0 : traceMax_[s];
  const double* __restrict x = rows_.x.data();
  const double* __restrict y = rows_.y.data();
  const double* __restrict z = rows_.z.data();
  const double* __restrict nx = rows_.nx.data();
  const double* __restrict ny = rows_.ny.data();
  const double* __restrict nz = rows_.nz.data();
  const double* __restrict spent = spent_.data();
  double* __restrict zero = storage;
  double* __restrict smooth = storage + rows;
  double zeroUnit = 0.0, smoothUnit = 0.0;
  int zeroOver = 0, smoothOver = 0;
  const auto lower = [](double p, double q) { return p < q ? p : q; };
  const auto upper = [](double p, double q) { return p > q ? p : q; };
  // Whether the exact check could still take this pair (mixed_pairs.hpp):
  // the cap only fills, so what is spent now bounds what the reserve sees
  const double pairs = static_cast<double>(rows) * static_cast<double>(j1 - j0);
  const bool checkLeft = reservedPairs_ + pairs <= maxCheckedPairs_;
  int zeroOut = 0, smoothOut = 0;
  // In blocks of receivers, so that a pair decided for refinement stops.
  // Once the cap is spent the first block is one receiver: both its
  // bounds miss in most such screens (of the 35 million at N = 1e6 on
  // scene A, 32 million stop), and a whole first block was most of their
  // cost. Whether a screen stops does not depend on the blocks (on any
  // receiver's misses), only how soon.
  Index block = checkLeft ? kScreenBlock : 1;
  for (Index b0 = i0; b0 < i1; b0 += block, block = kScreenBlock) {
    const Index b1 = std::min(i1, b0 + block);
#pragma omp simd reduction(max : zeroUnit, smoothUnit) reduction(| : zeroOut, smoothOut, zeroOver, smoothOver)
    for (Index i = b0; i < b1; ++i) {
      const double dlo[3] = {lo0 - x[i], lo1 - y[i], lo2 - z[i]};
      const double dhi[3] = {hi0 - x[i], hi1 - y[i], hi2 - z[i]};
      const double n[3] = {nx[i], ny[i], nz[i]};
      const double v[3] = {x[i] - o0, y[i] - o1, z[i] - o2};
      const double nl[3] = {nlo0, nlo1, nlo2}, nh[3] = {nhi0, nhi1, nhi2};
      double aLo = 0, aHi = 0, ownLo = 0, ownHi = 0, gap2 = 0, far2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double p = n[k] * dlo[k], q = n[k] * dhi[k];
        aLo += lower(p, q);
        aHi += upper(p, q);
        const double pl = nl[k] * v[k], ph = nh[k] * v[k];
        ownLo += lower(pl, ph);
        ownHi += upper(pl, ph);
        const double g = upper(upper(dlo[k], -dhi[k]), 0.0);
        gap2 += g * g;
        far2 += upper(dlo[k] * dlo[k], dhi[k] * dhi[k]);
      }
      aLo -= pad;
      aHi += pad;
      const double bLo = upper(pairB.lo, ownLo - eHi) - pad, bHi = lower(pairB.hi, ownHi - eLo) + pad;
      const double r2 = upper(gap2, kCoincidentSquaredDistance<double>);
      const double cap = 1.0 / r2, inv = cap * cap;
      // Every product computed, then selected: no floating-point operation
      // under a branch, which GCC (trapping math) will not if-convert, so
      // that the loop vectorises (it ran scalar)
      const double absA = upper(-aLo, aHi), absB = upper(-bLo, bHi);
      const double negA = upper(0.0, -aLo), negB = upper(0.0, -bLo);
      const bool someFacing = (aHi > 0.0) & (bHi > 0.0);
      const bool allFacing = (aLo > 0.0) & (bLo > 0.0), noneFacing = !someFacing;
      // The moment terms, with source moments (trace 0 without):
      // |1/2 H : M| <= 14 |b| tr(M) / r^5 (mixed_pairs.hpp). The square
      // root vectorises: this file is built with -fno-math-errno
      const double moment = 14.0 * absB * traceS * inv * std::sqrt(cap);
      const double facingAll = lower(aHi * bHi * inv, cap) + moment;
      const double clampedAll = lower(upper(negA * absB, absA * negB) * inv, cap) + moment;
      const double facing = someFacing ? facingAll : 0.0;
      const double clamped = allFacing ? 0.0 : clampedAll;
      const double farInv = kLowerMargin / (far2 * far2);
      // The least |a| over the range (0 when it holds 0), and |b|'s
      const double minA = upper(upper(aLo, -aHi), 0.0);
      const double minB = upper(upper(bLo, -bHi), 0.0);
      const double zeroLowAll = (aLo * bLo * farInv - moment) * weight;
      const double smoothLowAll = (minA * minB * farInv - moment) * weight;
      const double zeroLow = allFacing ? zeroLowAll : 0.0;
      const double smoothLow = noneFacing ? smoothLowAll : 0.0;
      zeroOut |= spent[i] + zeroLow > tolerance_ ? 1 : 0;
      smoothOut |= spent[i] + smoothLow > tolerance_ ? 1 : 0;
      const double zeroBound = kBoundMargin * facing * weight;
      zero[i - i0] = zeroBound;
      const double smoothBound = kBoundMargin * clamped * weight;
      smooth[i - i0] = smoothBound;
      // fits() of both bounds, in the same pass
      zeroOver |= spent[i] + zeroBound > tolerance_ ? 1 : 0;
      smoothOver |= spent[i] + smoothBound > tolerance_ ? 1 : 0;
      zeroUnit = upper(zeroUnit, kBoundMargin * facing * area);
      smoothUnit = upper(smoothUnit, kBoundMargin * clamped * area);
    }
    if (!checkLeft && zeroOver != 0 && (!smoothAllowed || smoothOver != 0)) {
      sc.decidedRefine = true;
      break;
    }
  }
  e.zeroUnit = zeroUnit;
  e.smoothUnit = smoothUnit;
  sc.zeroMisses = zeroOver != 0;
  sc.smoothMisses = smoothOver != 0;
  sc.zeroRejected = zeroOut != 0;
  sc.smoothRejected = smoothOut != 0;
  // The sample tier: a receiver whose exact error has no room rejects the
  // model. The receivers with the largest bounds are sampled, ties to the first.
  const auto sample = [&](const double* err, bool& zeroRejected, bool& smoothRejected) {
    std::array<size_t, kScreenSamples> top;
    int count = 0;
    for (size_t k = 0; k < static_cast<size_t>(rows); ++k) {
      int m = count < kScreenSamples ? count++ : kScreenSamples;
      while (m > 0 && err[k] > err[top[static_cast<size_t>(m - 1)]]) {
        if (m < kScreenSamples) top[static_cast<size_t>(m)] = top[static_cast<size_t>(m - 1)];
        --m;
      }
      if (m < kScreenSamples) top[static_cast<size_t>(m)] = k;
    }
    for (int m = 0; m < count; ++m) {
      const Index i = i0 + static_cast<Index>(top[static_cast<size_t>(m)]);
      const auto sums = receiverErrors(i, j0, j1);
      sc.sampledPairs += j1 - j0;
      const double spent = spent_[static_cast<size_t>(i)];
      zeroRejected = zeroRejected || spent + sums[0] > tolerance_;
      smoothRejected = smoothRejected || spent + sums[1] > tolerance_;
    }
  };
  if (zeroOver == 0) {  // admitted on the bound
    sc.zeroRejected = false;
    return sc;
  }
  if (sc.decidedRefine || !checkLeft) return sc;  // only a bound that fits can admit it
  if (!sc.zeroRejected) sample(e.zero, sc.zeroRejected, sc.smoothRejected);
  if (sc.zeroRejected && smoothAllowed && !sc.smoothRejected && smoothOver != 0) {
    bool zeroAgain = sc.zeroRejected;
    sample(e.smooth, zeroAgain, sc.smoothRejected);
  }
  return sc;
}

bool MixedPairBudget::fits(int target, const double* err) const {
  const auto i0 = static_cast<size_t>(tree_.patchBegin[static_cast<size_t>(target)]);
  const auto rows = static_cast<size_t>(tree_.patchesIn(target));
  for (size_t k = 0; k < rows; ++k) {
    if (spent_[i0 + k] + err[k] > tolerance_) return false;
  }
  return true;
}

bool MixedPairBudget::reserveCheck(int target, int source, const Screen& sc, bool smoothAllowed) {
  ++counts_.screenedNodePairs;
  counts_.sampledPairs += sc.sampledPairs;
  if (sc.decidedRefine) {
    ++counts_.refinedAfterCapNodePairs;
    return false;
  }
  if (!sc.zeroMisses && fits(target, sc.bound.zero)) return false;  // admitted on the bound
  if (sc.zeroRejected && (!smoothAllowed || sc.smoothRejected)) return false;  // refined
  if (sc.zeroRejected && !sc.smoothMisses && fits(target, sc.bound.smooth)) return false;  // smooth on the bound
  const double pairs = static_cast<double>(tree_.patchesIn(target)) * static_cast<double>(tree_.patchesIn(source));
  if (reservedPairs_ + pairs > maxCheckedPairs_) {
    ++counts_.cappedNodePairs;
    return false;
  }
  reservedPairs_ += pairs;
  return true;
}

MixedPairBudget::Treatment MixedPairBudget::admit(int target, int source, const Screen& sc,
                                                  const Errors* exact, bool smoothAllowed, double priority) {
  if (sc.decidedRefine) return Treatment::Refine;  // its rows are incomplete
  const auto i0 = static_cast<size_t>(tree_.patchBegin[static_cast<size_t>(target)]);
  if (exact) {
    ++counts_.checkedNodePairs;
    counts_.checkedPairs += tree_.patchesIn(target) * tree_.patchesIn(source);
  }
  const auto spend = [&](const double* err, Treatment treatment, double unit) {
    const auto rows = static_cast<size_t>(tree_.patchesIn(target));
    for (size_t k = 0; k < rows; ++k) spent_[i0 + k] += err[k];
    admitted_.push_back({target, source, treatment, unit, exact == nullptr, priority});
    if (!exact) ++counts_.boundAdmittedNodePairs;
    return treatment;
  };
  if (exact) {
    if (fits(target, exact->zero)) return spend(exact->zero, Treatment::Zero, exact->zeroUnit);
    if (smoothAllowed && fits(target, exact->smooth)) return spend(exact->smooth, Treatment::Smooth, exact->smoothUnit);
    return Treatment::Refine;
  }
  const Errors& b = sc.bound;
  if (!sc.zeroRejected && !sc.zeroMisses && fits(target, b.zero)) return spend(b.zero, Treatment::Zero, b.zeroUnit);
  if (smoothAllowed && !sc.smoothRejected && !sc.smoothMisses && fits(target, b.smooth)) {
    return spend(b.smooth, Treatment::Smooth, b.smoothUnit);
  }
  return Treatment::Refine;
}

void MixedPairBudget::spendDropped(std::vector<Index> rows, double spend) {
  for (Index r : rows) spent_[static_cast<size_t>(r)] += spend;
  droppedRows_.push_back(std::move(rows));
}

double MixedPairBudget::largestSpent() const {
  if (largestSpent_ >= 0.0) return largestSpent_;
  return spent_.empty() ? 0.0 : *std::max_element(spent_.begin(), spent_.end());
}

void MixedPairBudget::release() {
  largestSpent_ = largestSpent();
  rows_ = RowPatches{};
  traceMax_ = {};
  weightPrefix_ = {};
  areaPrefix_ = {};
  boxes_ = nullptr;
}

double MixedPairBudget::realisedBound(const RgbField& xRows) const {
  if (admitted_.empty() && droppedRows_.empty()) return 0.0;
  // max |x_jc| / w_j of one row
  const auto rowRatio = [&](Index r) {
    const double x = xRows.row(r).cwiseAbs().maxCoeff(), w = weights_[static_cast<size_t>(r)];
    return w > 0.0 ? x / w : (x > 0.0 ? INFINITY : 0.0);
  };
  const auto nodes = static_cast<size_t>(tree_.nodes());
  // max |x_j| / w_j per node, bottom-up (children follow their parent)
  std::vector<double> ratio(nodes, 0.0);
  for (int node = tree_.nodes() - 1; node >= 0; --node) {
    const auto u = static_cast<size_t>(node);
    if (tree_.isLeaf(node)) {
      for (Index r = tree_.patchBegin[u]; r < tree_.patchEnd[u]; ++r) {
        ratio[u] = std::max(ratio[u], rowRatio(r));
      }
    }
    const int p = tree_.parent[u];
    if (p >= 0) ratio[static_cast<size_t>(p)] = std::max(ratio[static_cast<size_t>(p)], ratio[u]);
  }
  // Per target: the largest ratio over its admitted sources, then down to the leaves
  std::vector<double> target(nodes, 0.0);
  for (const auto& a : admitted_) {
    target[static_cast<size_t>(a.target)] = std::max(target[static_cast<size_t>(a.target)], ratio[static_cast<size_t>(a.source)]);
  }
  // The dropped pairs' rows: each list's largest ratio, on each of its rows
  std::vector<double> dropped(droppedRows_.empty() ? 0 : spent_.size(), 0.0);
  for (const auto& rows : droppedRows_) {
    double largest = 0.0;
    for (Index r : rows) largest = std::max(largest, rowRatio(r));
    for (Index r : rows) {
      dropped[static_cast<size_t>(r)] = std::max(dropped[static_cast<size_t>(r)], largest);
    }
  }
  double largest = 0.0;
  for (int node = 0; node < tree_.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    const int p = tree_.parent[u];
    if (p >= 0) target[u] = std::max(target[u], target[static_cast<size_t>(p)]);
    if (!tree_.isLeaf(node) || (target[u] == 0.0 && dropped.empty())) continue;
    for (Index r = tree_.patchBegin[u]; r < tree_.patchEnd[u]; ++r) {
      const double spent = spent_[static_cast<size_t>(r)];
      const double ratio =
          dropped.empty() ? target[u] : std::max(target[u], dropped[static_cast<size_t>(r)]);
      if (spent > 0.0 && ratio > 0.0) largest = std::max(largest, spent * ratio);
    }
  }
  return largest;
}

}  // namespace radfmm
