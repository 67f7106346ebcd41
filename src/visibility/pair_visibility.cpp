#include "visibility/pair_visibility.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numeric>

#include "core/error.hpp"

namespace radfmm {

// Chosen by measurement (issue 12, part 2): scene C at N = 2,034, direct,
// point rule, double, converged to 1e-6, each k against k = 64 (this
// machine, loaded; setup seconds of the rays on 2 threads):
//
//   k    max abs   mean abs   rays     setup
//   1    0.225     3.8e-3      1.4 M   0.17 s
//   4    0.068     1.3e-3      5.7 M   0.40 s
//   9    0.048     0.94e-3    12.8 M   0.50 s
//   16   0.022     0.54e-3    22.7 M   0.70 s
//   64   (reference)          91.0 M   2.54 s
//
// One centroid ray per pair darkens every patch whose centroid is hidden
// though most of it is lit (floor triangles cut by a block's footprint,
// ceiling triangles over the light's edge): 57/255 at worst. 16 costs 4x
// the rays' time of 1 (the rays of one pair are coherent) and cuts the
// worst error 10x, to 6/255. Against k = 256 (experiments/visibility_samples.sh,
// default form factor, float; results/visibility/summary-samples.csv) the
// same run gives 16: max 0.026, mean 5.8e-4; 64: 0.017, 2.7e-4; and 16 at
// N = 5,048: 0.024, 2.5e-4. The default is a cost compromise: the fast
// methods' targets (1/255, 1e-4) are not met by V's sampling itself.
const int kDefaultVisibilitySamples = 16;
// 256 (16 x 16): enough for a many-ray reference to judge the default by
// (experiments/visibility_samples.sh: 64 was too close to it: k = 25 and 36
// came out further from 64 than 16 did), and the most a stored V takes: the
// correction keeps the unoccluded count of a pair with V < 1 in one byte.
const int kMaxVisibilitySamples = 256;

namespace {

int squareRoot(long k) {
  const long m = std::lround(std::sqrt(static_cast<double>(k)));
  return m * m == k ? static_cast<int>(m) : 0;
}

// A stride coprime with k near k / golden ratio: consecutive samples of one
// triangle pair with samples far apart in the other's raster order.
int spreadingStride(int k) {
  int s = std::max(1, static_cast<int>(std::lround(k * 0.6180339887)));
  while (std::gcd(s, k) != 1) ++s;
  return s % k == 0 ? 1 : s;
}

}  // namespace

void checkVisibilitySamples(long k) {
  if (!(k >= 1 && k <= kMaxVisibilitySamples) || squareRoot(k) == 0) {
    throw InputError(fmt::format(
        "--visibility-samples must be a square number (1, 4, 9, ...) from 1 to {}, got {}",
        kMaxVisibilitySamples, k));
  }
}

std::vector<std::array<double, 2>> stratifiedSamples(int k) {
  checkVisibilitySamples(k);
  const int m = squareRoot(k);
  std::vector<std::array<double, 2>> uv;
  // Cells of the m x m barycentric grid: upward triangles (a, b), (a+1, b),
  // (a, b+1), then the downward ones between them, row by row.
  for (int a = 0; a < m; ++a) {
    for (int b = 0; a + b < m; ++b) {
      uv.push_back({(a + 1.0 / 3.0) / m, (b + 1.0 / 3.0) / m});
      if (a + b + 2 <= m) uv.push_back({(a + 2.0 / 3.0) / m, (b + 2.0 / 3.0) / m});
    }
  }
  return uv;
}

PairVisibility::PairVisibility(const Patches& patches, const OcclusionScene& scene, int samples)
    : scene_(scene), k_(samples), stride_(spreadingStride(samples)) {
  const auto uv = stratifiedSamples(samples);
  const Index n = patches.size();
  points_.resize(static_cast<std::size_t>(n) * k_ * 3);
  for (Index i = 0; i < n; ++i) {
    const auto v = [&](int c) {
      return scene.frame().fromWorld(Vec3(patches.vertices(i, 3 * c), patches.vertices(i, 3 * c + 1),
                                          patches.vertices(i, 3 * c + 2)));
    };
    const Vec3 v0 = v(0), v1 = v(1), v2 = v(2);
    for (int s = 0; s < k_; ++s) {
      const Vec3 p = (1.0 - uv[s][0] - uv[s][1]) * v0 + uv[s][0] * v1 + uv[s][1] * v2;
      for (int d = 0; d < 3; ++d) {
        points_[(static_cast<std::size_t>(i) * k_ + s) * 3 + d] = static_cast<float>(p[d]);
      }
    }
  }
}

void PairVisibility::appendQueries(Index i, Index j, std::vector<SegmentQuery>& out) const {
  for (int a = 0; a < k_; ++a) appendQuery(i, j, a, out);
}

void PairVisibility::appendQuery(Index i, Index j, int a, std::vector<SegmentQuery>& out) const {
  const Index lo = std::min(i, j), hi = std::max(i, j);
  const int b = static_cast<int>((static_cast<long>(a) * stride_) % k_);
  SegmentQuery q;
  const float* pa = &points_[(static_cast<std::size_t>(lo) * k_ + a) * 3];
  const float* pb = &points_[(static_cast<std::size_t>(hi) * k_ + b) * 3];
  for (int d = 0; d < 3; ++d) {
    q.a[d] = pa[d];
    q.b[d] = pb[d];
  }
  q.from = static_cast<unsigned>(lo);
  q.to = static_cast<unsigned>(hi);
  out.push_back(q);
}

double PairVisibility::fraction(const std::uint8_t* occluded) const {
  int open = 0;
  for (int a = 0; a < k_; ++a) open += occluded[a] ? 0 : 1;
  return static_cast<double>(open) / k_;
}

double PairVisibility::operator()(Index i, Index j) const {
  std::vector<SegmentQuery> queries;
  appendQueries(i, j, queries);
  std::vector<std::uint8_t> hit(queries.size());
  scene_.occluded(queries, hit);
  return fraction(hit.data());
}

}  // namespace radfmm
