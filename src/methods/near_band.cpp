#include "methods/near_band.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "core/timer.hpp"
#include "kernel/form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/near_field_correction.hpp"

namespace radfmm {

namespace {

// Sources per block (one vectorised loop) and blocks per superblock (one
// reach test skips 1,024 sources): at N = 20,000 a receiver makes about 20
// superblock and a few dozen block tests before any pair arithmetic.
constexpr Index kBandBlock = 32;
constexpr Index kBlocksPerSuper = 32;
// A block whose triangles share one plane to this (kernel-frame units, the
// scene spans [-1, 1]; normals to the same in radians) skips receivers on or
// behind that plane: every pair there has cos_j <= 0 under both rules, or,
// for a gently curved wall (scene B's left wall is 3.2 mm off planar over
// 560 mm; its blocks of 32 deviate by ~1e-5), cos_j below 1e-4 / r, where
// the band's correction, a fraction near-tol of a factor that small, is
// far below rounding of the row sum.
constexpr double kPlanarTolerance = 1e-4;

// Spreads the low 10 bits of v to every third bit.
std::uint32_t spread(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x30000ffu;
  v = (v | (v << 8)) & 0x300f00fu;
  v = (v | (v << 4)) & 0x30c30c3u;
  v = (v | (v << 2)) & 0x9249249u;
  return v;
}

struct Box {
  std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  void add(double x, double y, double z) {
    lo = {std::min(lo[0], x), std::min(lo[1], y), std::min(lo[2], z)};
    hi = {std::max(hi[0], x), std::max(hi[1], y), std::max(hi[2], z)};
  }
  void add(const Box& b) {
    add(b.lo[0], b.lo[1], b.lo[2]);
    add(b.hi[0], b.hi[1], b.hi[2]);
  }
  // Squared distance from p to the box, and to its farthest corner.
  double near2(const double p[3]) const {
    double s = 0;
    for (int d = 0; d < 3; ++d) {
      const double e = std::max({lo[static_cast<size_t>(d)] - p[d], 0.0, p[d] - hi[static_cast<size_t>(d)]});
      s += e * e;
    }
    return s;
  }
  double far2(const double p[3]) const {
    double s = 0;
    for (int d = 0; d < 3; ++d) {
      const double e = std::max(std::abs(lo[static_cast<size_t>(d)] - p[d]), std::abs(p[d] - hi[static_cast<size_t>(d)]));
      s += e * e;
    }
    return s;
  }
  // Largest n . (q - p) over the box's corners q.
  double ahead(const double p[3], const double n[3]) const {
    double s = 0;
    for (int d = 0; d < 3; ++d) {
      const auto k = static_cast<size_t>(d);
      s += std::max(n[d] * (lo[k] - p[d]), n[d] * (hi[k] - p[d]));
    }
    return s;
  }
};

struct Block {
  Index begin = 0, end = 0;
  Box centres, vertices;
  double maxOuter2 = 0, minInner2 = INFINITY, maxFine2 = 0, minFine2 = INFINITY;
  bool planar = false;
  double plane[4] = {0, 0, 0, 0};  // n, n . x on the plane
};

template <typename Real>
class NearBandImpl final : public NearBand {
 public:
  NearBandImpl(const Patches& patches, double inner, double fine, double outer) {
    Timer timer;
    const Index n = patches.size();
    const KernelFrame frame = kernelFrame(patches);
    const double inv = 1.0 / frame.scale;
    const Eigen::VectorXd size = triangleSizes(patches) * inv;
    // Morton order of the centres
    std::vector<std::uint64_t> key(static_cast<size_t>(n));
    for (Index i = 0; i < n; ++i) {
      std::uint32_t code = 0;
      for (int d = 0; d < 3; ++d) {
        const double u = ((patches.centre(i, d) - frame.origin[d]) * inv + 1.0) * 511.5;
        code |= spread(static_cast<std::uint32_t>(std::clamp(u, 0.0, 1023.0))) << d;
      }
      key[static_cast<size_t>(i)] = (static_cast<std::uint64_t>(code) << 32) | static_cast<std::uint64_t>(i);
    }
    std::sort(key.begin(), key.end());
    order_.resize(static_cast<size_t>(n));
    for (Index s = 0; s < n; ++s) order_[static_cast<size_t>(s)] = static_cast<Index>(key[static_cast<size_t>(s)] & 0xffffffffu);

    const auto un = static_cast<size_t>(n);
    for (auto* v : {&cx_, &cy_, &cz_, &nx_, &ny_, &nz_, &aop_, &inner2_, &fine2_, &outer2_}) v->resize(un);
    for (auto& q : q_) q.resize(un);
    for (auto& q : o_) q.resize(un);
    const double areaFactor = std::numbers::inv_pi * inv * inv;
    std::vector<std::array<double, 9>> vert(un);
    for (Index s = 0; s < n; ++s) {
      const Index i = order_[static_cast<size_t>(s)];
      const auto k = static_cast<size_t>(s);
      auto& v = vert[k];
      for (int c = 0; c < 3; ++c) {
        for (int d = 0; d < 3; ++d) v[static_cast<size_t>(3 * c + d)] = (patches.vertices(i, 3 * c + d) - frame.origin[d]) * inv;
      }
      cx_[k] = static_cast<Real>((patches.centre(i, 0) - frame.origin[0]) * inv);
      cy_[k] = static_cast<Real>((patches.centre(i, 1) - frame.origin[1]) * inv);
      cz_[k] = static_cast<Real>((patches.centre(i, 2) - frame.origin[2]) * inv);
      nx_[k] = static_cast<Real>(patches.normal(i, 0));
      ny_[k] = static_cast<Real>(patches.normal(i, 1));
      nz_[k] = static_cast<Real>(patches.normal(i, 2));
      aop_[k] = static_cast<Real>(patches.area(i) * areaFactor);
      const double r = size(i);
      inner2_[k] = static_cast<Real>(inner * inner * r * r);
      outer2_[k] = static_cast<Real>(outer * outer * r * r);
      fine2_[k] = static_cast<Real>(fine * fine * r * r);
      for (int p = 0; p < kBandPoints; ++p) {
        double q[3];
        bandPoint(v.data(), p, q);
        for (int d = 0; d < 3; ++d) q_[static_cast<size_t>(3 * p + d)][k] = static_cast<Real>(q[d]);
      }
      for (int p = 0; p < kOuterPoints; ++p) {
        double q[3];
        outerPoint(v.data(), p, q);
        for (int d = 0; d < 3; ++d) o_[static_cast<size_t>(3 * p + d)][k] = static_cast<Real>(q[d]);
      }
    }
    // Blocks and superblocks
    for (Index b0 = 0; b0 < n; b0 += kBandBlock) {
      Block b;
      b.begin = b0;
      b.end = std::min(n, b0 + kBandBlock);
      const Index first = order_[static_cast<size_t>(b0)];
      const double pn[3] = {patches.normal(first, 0), patches.normal(first, 1), patches.normal(first, 2)};
      const double off = pn[0] * cx_[static_cast<size_t>(b0)] + pn[1] * cy_[static_cast<size_t>(b0)] + pn[2] * cz_[static_cast<size_t>(b0)];
      b.planar = true;
      for (Index s = b.begin; s < b.end; ++s) {
        const auto k = static_cast<size_t>(s);
        const Index i = order_[k];
        b.centres.add(cx_[k], cy_[k], cz_[k]);
        const auto& v = vert[k];
        for (int c = 0; c < 3; ++c) {
          b.vertices.add(v[static_cast<size_t>(3 * c)], v[static_cast<size_t>(3 * c + 1)], v[static_cast<size_t>(3 * c + 2)]);
          const double h = pn[0] * v[static_cast<size_t>(3 * c)] + pn[1] * v[static_cast<size_t>(3 * c + 1)] + pn[2] * v[static_cast<size_t>(3 * c + 2)] - off;
          if (std::abs(h) > kPlanarTolerance) b.planar = false;
        }
        for (int d = 0; d < 3; ++d) {
          if (std::abs(patches.normal(i, d) - pn[d]) > kPlanarTolerance) b.planar = false;
        }
        b.maxOuter2 = std::max<double>(b.maxOuter2, outer2_[k]);
        b.minInner2 = std::min<double>(b.minInner2, inner2_[k]);
        b.maxFine2 = std::max<double>(b.maxFine2, fine2_[k]);
        b.minFine2 = std::min<double>(b.minFine2, fine2_[k]);
      }
      b.plane[0] = pn[0];
      b.plane[1] = pn[1];
      b.plane[2] = pn[2];
      b.plane[3] = off;
      blocks_.push_back(b);
    }
    for (size_t b0 = 0; b0 < blocks_.size(); b0 += kBlocksPerSuper) {
      Super s;
      s.first = b0;
      s.last = std::min(blocks_.size(), b0 + kBlocksPerSuper);
      for (size_t b = s.first; b < s.last; ++b) {
        s.centres.add(blocks_[b].centres);
        s.maxOuter2 = std::max(s.maxOuter2, blocks_[b].maxOuter2);
      }
      supers_.push_back(s);
    }
    // Count the band's pairs once (the traversal of an apply, no arithmetic)
    Index count = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : count)
    for (Index s = 0; s < n; ++s) {
      forEachBlock(s, [&](const Block& b, const double p[3]) {
        for (Index j = b.begin; j < b.end; ++j) {
          const auto k = static_cast<size_t>(j);
          const double dx = cx_[k] - p[0], dy = cy_[k] - p[1], dz = cz_[k] - p[2];
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (r2 >= inner2_[k] && r2 < outer2_[k]) ++count;
        }
      });
    }
    pairs_ = count;
    seconds_ = timer.seconds();
  }

  void addTo(const RgbField& x, RgbField& y) const override {
    const Index n = static_cast<Index>(order_.size());
    std::vector<Real> wr(static_cast<size_t>(n)), wg(static_cast<size_t>(n)), wb(static_cast<size_t>(n));
    for (Index s = 0; s < n; ++s) {
      const auto k = static_cast<size_t>(s);
      const Index i = order_[k];
      wr[k] = static_cast<Real>(aop_[k] * x(i, 0));
      wg[k] = static_cast<Real>(aop_[k] * x(i, 1));
      wb[k] = static_cast<Real>(aop_[k] * x(i, 2));
    }
#pragma omp parallel for schedule(dynamic, 64)
    for (Index s = 0; s < n; ++s) {
      double acc[3] = {0, 0, 0};
      forEachBlock(s, [&](const Block& b, const double p[3]) {
        // The 6-point loop only where a pair may be closer than the fine
        // radius, the 4-point loop only where one may be beyond it
        Real part[3];
        if (b.centres.near2(p) < b.maxFine2) {
          blockGather(b, s, wr.data(), wg.data(), wb.data(), part);
          acc[0] += part[0];
          acc[1] += part[1];
          acc[2] += part[2];
        }
        if (b.centres.far2(p) >= b.minFine2) {
          outerGather(b, s, wr.data(), wg.data(), wb.data(), part);
          acc[0] += part[0];
          acc[1] += part[1];
          acc[2] += part[2];
        }
      });
      const Index i = order_[static_cast<size_t>(s)];
      y(i, 0) += acc[0];
      y(i, 1) += acc[1];
      y(i, 2) += acc[2];
    }
  }

  Index pairs() const override { return pairs_; }
  std::size_t bytes() const override {
    return order_.size() * (sizeof(Index) + (10 + 3 * kBandPoints + 3 * kOuterPoints) * sizeof(Real)) +
           blocks_.size() * sizeof(Block) + supers_.size() * sizeof(Super);
  }
  double setupSeconds() const override { return seconds_; }

 private:
  struct Super {
    size_t first = 0, last = 0;
    Box centres;
    double maxOuter2 = 0;
  };

  // Calls visit(block, receiver point) for each block receiver s (sorted
  // index) may have band pairs with.
  template <typename Visit>
  void forEachBlock(Index s, Visit&& visit) const {
    const auto k = static_cast<size_t>(s);
    const double p[3] = {cx_[k], cy_[k], cz_[k]};
    const double nr[3] = {nx_[k], ny_[k], nz_[k]};
    for (const Super& sup : supers_) {
      if (sup.centres.near2(p) >= sup.maxOuter2) continue;
      for (size_t bi = sup.first; bi < sup.last; ++bi) {
        const Block& b = blocks_[bi];
        if (b.centres.near2(p) >= b.maxOuter2) continue;       // all beyond the band
        if (b.centres.far2(p) < b.minInner2) continue;         // all in the exact band
        if (b.vertices.ahead(p, nr) <= 0.0) continue;          // behind the receiver
        if (b.planar && b.plane[0] * p[0] + b.plane[1] * p[1] + b.plane[2] * p[2] - b.plane[3] <=
                            kPlanarTolerance) {
          continue;  // on or behind the block's plane: cos_j <= 0
        }
        visit(b, p);
      }
    }
  }

  // The band's kernel over one block: (6-point quadrature - point) where
  // the pair is in [inner, fine), 0 elsewhere; branch-free so that it
  // vectorises.
  void blockGather(const Block& b, Index s, const Real* __restrict wr,
                   const Real* __restrict wg, const Real* __restrict wb, Real out[3]) const {
    const auto k = static_cast<size_t>(s);
    const Real xi = cx_[k], yi = cy_[k], zi = cz_[k];
    const Real ni0 = nx_[k], ni1 = ny_[k], ni2 = nz_[k];
    const Real* __restrict sx = cx_.data();
    const Real* __restrict sy = cy_.data();
    const Real* __restrict sz = cz_.data();
    const Real* __restrict snx = nx_.data();
    const Real* __restrict sny = ny_.data();
    const Real* __restrict snz = nz_.data();
    const Real* __restrict lo2 = inner2_.data();
    const Real* __restrict hi2 = fine2_.data();
    const Real* q[3 * kBandPoints];
    for (int m = 0; m < 3 * kBandPoints; ++m) q[m] = q_[static_cast<size_t>(m)].data();
    constexpr Real w0 = static_cast<Real>(kBandRule[0].w), w3 = static_cast<Real>(kBandRule[3].w);
    Real accR = 0, accG = 0, accB = 0;
#pragma omp simd reduction(+ : accR, accG, accB)
    for (Index j = b.begin; j < b.end; ++j) {
      const Real dx = sx[j] - xi, dy = sy[j] - yi, dz = sz[j] - zi;
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real mj0 = snx[j], mj1 = sny[j], mj2 = snz[j];
      Real quadA = 0, quadB = 0;
      for (int m = 0; m < 3; ++m) {
        quadA += pointKernel(q[3 * m][j] - xi, q[3 * m + 1][j] - yi, q[3 * m + 2][j] - zi, ni0,
                             ni1, ni2, mj0, mj1, mj2);
        quadB += pointKernel(q[9 + 3 * m][j] - xi, q[9 + 3 * m + 1][j] - yi,
                             q[9 + 3 * m + 2][j] - zi, ni0, ni1, ni2, mj0, mj1, mj2);
      }
      const Real point = pointKernel(dx, dy, dz, ni0, ni1, ni2, mj0, mj1, mj2);
      const Real g = w0 * quadA + w3 * quadB - point;
      const Real band = (r2 >= lo2[j] && r2 < hi2[j]) ? g : Real(0);
      accR += band * wr[j];
      accG += band * wg[j];
      accB += band * wb[j];
    }
    out[0] = accR;
    out[1] = accG;
    out[2] = accB;
  }

  // The outer part: (4-point quadrature - point) where the pair is in
  // [max(inner, fine), outer); the centroid's kernel serves both rules, so
  // 4 evaluations a pair.
  void outerGather(const Block& b, Index s, const Real* __restrict wr,
                   const Real* __restrict wg, const Real* __restrict wb, Real out[3]) const {
    const auto k = static_cast<size_t>(s);
    const Real xi = cx_[k], yi = cy_[k], zi = cz_[k];
    const Real ni0 = nx_[k], ni1 = ny_[k], ni2 = nz_[k];
    const Real* __restrict sx = cx_.data();
    const Real* __restrict sy = cy_.data();
    const Real* __restrict sz = cz_.data();
    const Real* __restrict snx = nx_.data();
    const Real* __restrict sny = ny_.data();
    const Real* __restrict snz = nz_.data();
    const Real* __restrict lo2 = inner2_.data();
    const Real* __restrict mid2 = fine2_.data();
    const Real* __restrict hi2 = outer2_.data();
    const Real* __restrict q0x = o_[0].data();
    const Real* __restrict q0y = o_[1].data();
    const Real* __restrict q0z = o_[2].data();
    const Real* __restrict q1x = o_[3].data();
    const Real* __restrict q1y = o_[4].data();
    const Real* __restrict q1z = o_[5].data();
    const Real* __restrict q2x = o_[6].data();
    const Real* __restrict q2y = o_[7].data();
    const Real* __restrict q2z = o_[8].data();
    constexpr Real w = static_cast<Real>(kOuterWeight);
    constexpr Real wc = static_cast<Real>(kOuterCentreWeight - 1.0);  // minus the point rule
    Real accR = 0, accG = 0, accB = 0;
#pragma omp simd reduction(+ : accR, accG, accB)
    for (Index j = b.begin; j < b.end; ++j) {
      const Real dx = sx[j] - xi, dy = sy[j] - yi, dz = sz[j] - zi;
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real mj0 = snx[j], mj1 = sny[j], mj2 = snz[j];
      const Real quad =
          pointKernel(q0x[j] - xi, q0y[j] - yi, q0z[j] - zi, ni0, ni1, ni2, mj0, mj1, mj2) +
          pointKernel(q1x[j] - xi, q1y[j] - yi, q1z[j] - zi, ni0, ni1, ni2, mj0, mj1, mj2) +
          pointKernel(q2x[j] - xi, q2y[j] - yi, q2z[j] - zi, ni0, ni1, ni2, mj0, mj1, mj2);
      const Real point = pointKernel(dx, dy, dz, ni0, ni1, ni2, mj0, mj1, mj2);
      const Real g = w * quad + wc * point;
      const Real band = (r2 >= lo2[j] && r2 >= mid2[j] && r2 < hi2[j]) ? g : Real(0);
      accR += band * wr[j];
      accG += band * wg[j];
      accB += band * wb[j];
    }
    out[0] = accR;
    out[1] = accG;
    out[2] = accB;
  }

  std::vector<Index> order_;  // sorted index -> patch
  std::vector<Real> cx_, cy_, cz_, nx_, ny_, nz_, aop_, inner2_, fine2_, outer2_;
  std::array<std::vector<Real>, 3 * kBandPoints> q_;   // 6-point rule, x y z per point
  std::array<std::vector<Real>, 3 * kOuterPoints> o_;  // outer 4-point rule's 3 non-centroid points
  std::vector<Block> blocks_;
  std::vector<Super> supers_;
  Index pairs_ = 0;
  double seconds_ = 0;
};

}  // namespace

// Measured by tests/test_triangle_quadrature.cpp (largest over 500 random
// non-sliver triangles per distance, both cosines >= 0.2): C = 0.061-0.070
// at d = 2-16 sizes (the 6-point rule's 0.006, the point rule's 0.43-0.46
// on the same triangles).
const double kOuterErrorConstant = 0.08;

double nearFineRadius(const FormFactorOptions& options) {
  const NearRadii radii = nearRadii(options);
  if (options.threshold > 0.0 || radii.band <= radii.exact) return radii.band;
  return std::clamp(std::pow(kOuterErrorConstant / options.nearTol, 0.25), radii.exact, radii.band);
}

std::unique_ptr<NearBand> makeNearBand(const Patches& patches, double inner, double fine,
                                       double outer, Precision precision) {
  if (precision == Precision::Float) {
    return std::make_unique<NearBandImpl<float>>(patches, inner, fine, outer);
  }
  return std::make_unique<NearBandImpl<double>>(patches, inner, fine, outer);
}

}  // namespace radfmm
