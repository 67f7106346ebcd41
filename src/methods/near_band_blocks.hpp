#pragma once
// The near band's source blocks (methods/near_band.cpp only): their sizes,
// the lane layouts one vectorised loop reads, what setup keeps of a block
// to decide whether a receiver visits it, and the visit flags. Apart from
// the band's setup and apply, which is a concept of its own.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/types.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm::near_band_detail {

// Sources per block (one vectorised loop: one AVX-512 register of floats,
// two of doubles) and blocks per superblock (one reach test skips 1,024
// sources in setup). Blocks of 32 wasted half their lanes on pairs outside
// the band (18.4 million lanes for 8.9 million pairs on scene B at N =
// 20,000); with 16 and per-receiver visit lists a band apply there fell
// from 83 to 22 ms (one loaded run; the point sum took 90-180 ms).
constexpr Index kBandBlock = 16;
constexpr size_t kBlocksPerSuper = 64;
// A block whose triangles share one plane to this (kernel-frame units, the
// scene spans [-1, 1]; normals to the same in radians) skips receivers on or
// behind that plane: every pair there has cos_j <= 0 under both rules, or,
// for a gently curved wall (scene B's left wall is 3.2 mm off planar over
// 560 mm; its blocks of 16 deviate by ~1e-5), cos_j below 1e-4 / r, where
// the band's correction, a fraction near-tol of a factor that small, is
// far below rounding of the row sum.
constexpr double kPlanarTolerance = 1e-4;

// Spreads the low 10 bits of v to every third bit.
inline std::uint32_t spread(std::uint32_t v) {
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
  // Squared distance between the boxes.
  double near2(const Box& b) const {
    double s = 0;
    for (size_t d = 0; d < 3; ++d) {
      const double e = std::max({lo[d] - b.hi[d], 0.0, b.lo[d] - hi[d]});
      s += e * e;
    }
    return s;
  }
  // Largest n . q - off over the box's corners q.
  double aboveMax(const double n[3], double off) const {
    double s = -off;
    for (size_t d = 0; d < 3; ++d) s += std::max(n[d] * lo[d], n[d] * hi[d]);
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

// The sources of one block in lanes (structure of arrays inside, array of
// structures outside): a receiver's pass over a block is one fixed-length
// vector loop whose addresses are offsets from one pointer, and whose
// partial sums stay in per-lane accumulators until the receiver's last
// block (a horizontal sum per block cost as much as the block's arithmetic).
// Lanes past the last source are padding: far away, normals 0, masked out,
// weight 0.
template <typename Real>
struct alignas(64) LaneBlock {
  Real cx[kBandBlock], cy[kBandBlock], cz[kBandBlock];
  Real nx[kBandBlock], ny[kBandBlock], nz[kBandBlock];
  // Squared radii bounding the 6-point rule, [fineLo2, fineHi2), the
  // 4-point rule, [outerLo2, outerHi2), and the moment rule, [outerHi2,
  // momentHi2)
  Real fineLo2[kBandBlock], fineHi2[kBandBlock], outerLo2[kBandBlock], outerHi2[kBandBlock];
  Real momentHi2[kBandBlock];
  Real m[6][kBandBlock];  // the second moment (secondMoment; its trace is
                          // summed in the loop: one array fewer to load)
};
// The quadrature points, apart: the moment rule's loop (most of a wide
// band's pairs) reads only the lane block
template <typename Real>
struct alignas(64) FineBlock {
  Real q[3 * kBandPoints][kBandBlock];  // the 6-point rule, x y z per point
};
template <typename Real>
struct alignas(64) OuterBlock {
  Real o[3 * kOuterPoints][kBandBlock];  // the 4-point rule's 3 non-centroid points, x y z
};
template <typename Real>
struct alignas(64) WeightBlock {
  Real r[kBandBlock], g[kBandBlock], b[kBandBlock];
};

// What setup knows of a block to decide whether a receiver needs it.
struct Block {
  Index begin = 0, end = 0;
  Box centres, vertices;
  double maxOuter2 = 0, minInner2 = INFINITY;
  double minOuter2 = INFINITY, maxMomentLo2 = 0;  // for blocks wholly in the moment range
  bool planar = false;
  double plane[4] = {0, 0, 0, 0};  // n, n . x on the plane
  int shape = kSeveralShapes;      // the one shape of its sources
};

// A receiver's visit of a block: the block's index and which loops run.
constexpr std::uint32_t kFineLoop = 1, kOuterLoop = 2, kMomentLoop = 4, kVisitShift = 3;
// Setup decides per pair, in double, whether a block has pairs in a loop's
// range; the loop decides again in Real. A pair this close (relative) to a
// boundary counts for both sides in setup, so rounding never drops it.
constexpr double kRangeSlack = 1e-4;

}  // namespace radfmm::near_band_detail
