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

MixedPairBudget::MixedPairBudget(const BoxTree& tree, RowPatches rows, std::vector<double> weights,
                                 double tolerance, double maxCheckPairs)
    : tree_(tree), rows_(std::move(rows)), weights_(std::move(weights)), tolerance_(tolerance),
      maxCheckPairs_(maxCheckPairs), spent_(weights_.size(), 0.0) {}

bool MixedPairBudget::checkable(int target, int source) const {
  return tolerance_ > 0.0 &&
         static_cast<double>(tree_.patchesIn(target)) * static_cast<double>(tree_.patchesIn(source)) <= maxCheckPairs_;
}

MixedPairBudget::Check MixedPairBudget::check(int target, int source) const {
  const auto t = static_cast<size_t>(target), s = static_cast<size_t>(source);
  const Index i0 = tree_.patchBegin[t], i1 = tree_.patchEnd[t];
  const Index j0 = tree_.patchBegin[s], j1 = tree_.patchEnd[s];
  Check c;
  c.zero.assign(static_cast<size_t>(i1 - i0), 0.0);
  c.smooth.assign(static_cast<size_t>(i1 - i0), 0.0);
  c.pairs = (i1 - i0) * (j1 - j0);
  const double* __restrict x = rows_.x.data();
  const double* __restrict y = rows_.y.data();
  const double* __restrict z = rows_.z.data();
  const double* __restrict nx = rows_.nx.data();
  const double* __restrict ny = rows_.ny.data();
  const double* __restrict nz = rows_.nz.data();
  const double* __restrict ap = rows_.areaOverPi.data();
  const double* __restrict w = weights_.data();
  // Per receiver: the clamped kernel (the zero model's error) and the
  // clamped side of the unclamped kernel (the smooth model's), weighted by
  // w_j and not
  for (Index i = i0; i < i1; ++i) {
    const auto u = static_cast<size_t>(i);
    const double xi = x[u], yi = y[u], zi = z[u], nxi = nx[u], nyi = ny[u], nzi = nz[u];
    double zw = 0, sw = 0, zu = 0, su = 0;
#pragma omp simd reduction(+ : zw, sw, zu, su)
    for (Index j = j0; j < j1; ++j) {
      const double dx = x[j] - xi, dy = y[j] - yi, dz = z[j] - zi;
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double a = nxi * dx + nyi * dy + nzi * dz;
      const double b = -(nx[j] * dx + ny[j] * dy + nz[j] * dz);
      const double inv = r2 > kCoincidentSquaredDistance<double> ? 1.0 / (r2 * r2) : 0.0;
      const double ab = a * b;
      const double facing = (a > 0.0 && b > 0.0 ? ab : 0.0) * inv * ap[j];
      const double clamped = (ab < 0.0 ? -ab : ab) * inv * ap[j] - facing;
      zu += facing;
      su += clamped;
      zw += facing * w[j];
      sw += clamped * w[j];
    }
    c.zero[u - static_cast<size_t>(i0)] = zw;
    c.smooth[u - static_cast<size_t>(i0)] = sw;
    c.zeroUnit = std::max(c.zeroUnit, zu);
    c.smoothUnit = std::max(c.smoothUnit, su);
  }
  return c;
}

MixedPairBudget::Treatment MixedPairBudget::admit(int target, int source, const Check& c,
                                                  bool smoothAllowed) {
  const auto i0 = static_cast<size_t>(tree_.patchBegin[static_cast<size_t>(target)]);
  const size_t nt = c.zero.size();
  checkedPairs_ += c.pairs;
  const auto fits = [&](const std::vector<double>& err) {
    for (size_t k = 0; k < nt; ++k) {
      if (spent_[i0 + k] + err[k] > tolerance_) return false;
    }
    return true;
  };
  const auto spend = [&](const std::vector<double>& err, Treatment treatment, double unit) {
    for (size_t k = 0; k < nt; ++k) spent_[i0 + k] += err[k];
    admitted_.push_back({target, source, treatment, unit});
    return treatment;
  };
  if (fits(c.zero)) return spend(c.zero, Treatment::Zero, c.zeroUnit);
  if (smoothAllowed && fits(c.smooth)) return spend(c.smooth, Treatment::Smooth, c.smoothUnit);
  return Treatment::Refine;
}

double MixedPairBudget::largestSpent() const {
  if (largestSpent_ >= 0.0) return largestSpent_;
  return spent_.empty() ? 0.0 : *std::max_element(spent_.begin(), spent_.end());
}

void MixedPairBudget::release() {
  largestSpent_ = largestSpent();
  rows_ = RowPatches{};
}

double MixedPairBudget::realisedBound(const RgbField& xRows) const {
  if (admitted_.empty()) return 0.0;
  const auto nodes = static_cast<size_t>(tree_.nodes());
  // max |x_j| / w_j per node, bottom-up (children follow their parent)
  std::vector<double> ratio(nodes, 0.0);
  for (int node = tree_.nodes() - 1; node >= 0; --node) {
    const auto u = static_cast<size_t>(node);
    if (tree_.isLeaf(node)) {
      for (Index r = tree_.patchBegin[u]; r < tree_.patchEnd[u]; ++r) {
        const double x = xRows.row(r).cwiseAbs().maxCoeff(), w = weights_[static_cast<size_t>(r)];
        ratio[u] = std::max(ratio[u], w > 0.0 ? x / w : (x > 0.0 ? INFINITY : 0.0));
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
  double largest = 0.0;
  for (int node = 0; node < tree_.nodes(); ++node) {
    const auto u = static_cast<size_t>(node);
    const int p = tree_.parent[u];
    if (p >= 0) target[u] = std::max(target[u], target[static_cast<size_t>(p)]);
    if (!tree_.isLeaf(node) || target[u] == 0.0) continue;
    for (Index r = tree_.patchBegin[u]; r < tree_.patchEnd[u]; ++r) {
      const double spent = spent_[static_cast<size_t>(r)];
      if (spent > 0.0) largest = std::max(largest, spent * target[u]);
    }
  }
  return largest;
}

}  // namespace radfmm
