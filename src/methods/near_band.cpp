#include "methods/near_band.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>

#include "core/timer.hpp"
#include "kernel/form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/near_band_blocks.hpp"
#include "methods/near_field_correction.hpp"

namespace radfmm {

namespace {

using namespace near_band_detail;

template <typename Real>
class NearBandImpl final : public NearBand {
 public:
  NearBandImpl(const Patches& patches, double inner, double fine, double mid,
               const NearRadii& radii, RowRange rows, const ShapeFacing* facing)
      : begin_(rows.begin), end_(rows.end < 0 ? patches.size() : rows.end) {
    Timer timer;
    const Index n = patches.size();
    if (begin_ < 0 || begin_ > end_ || end_ > n) {
      throw std::invalid_argument("NearBand: rows outside the patches");
    }
    const KernelFrame frame = kernelFrame(patches);
    const double inv = 1.0 / frame.scale;
    const Eigen::VectorXd size = triangleSizes(patches) * inv;
    // The shapes' proof, when given and the patches have shapes
    const bool byShape = facing && facing->shapes > 0;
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

    // Per source (sorted), in double for setup's decisions
    const auto un = static_cast<size_t>(n);
    const Index nBlocks = (n + kBandBlock - 1) / kBandBlock;
    lanes_.resize(static_cast<size_t>(nBlocks));
    fineLanes_.resize(static_cast<size_t>(nBlocks));
    outerLanes_.resize(static_cast<size_t>(nBlocks));
    aop_.resize(un);
    // In double, padded like the lanes (padding is in no range), once:
    // every page touched costs a fault, more than the arithmetic here
    const auto padded = static_cast<size_t>(nBlocks * kBandBlock);
    std::vector<double> px(padded, 1e3), py(padded, 1e3), pz(padded, 1e3);
    std::vector<double> in2(padded, INFINITY), fi2(padded, 0.0), olo2(padded, INFINITY),
        mlo2(padded, INFINITY), ou2(padded, 0.0);
    const double areaFactor = std::numbers::inv_pi * inv * inv;
    std::vector<std::array<double, 9>> vert(un);
    for (Index s = 0; s < n; ++s) {
      const Index i = order_[static_cast<size_t>(s)];
      const auto k = static_cast<size_t>(s);
      auto& v = vert[k];
      for (int cc = 0; cc < 3; ++cc) {
        for (int d = 0; d < 3; ++d) v[static_cast<size_t>(3 * cc + d)] = (patches.vertices(i, 3 * cc + d) - frame.origin[d]) * inv;
      }
      LaneBlock<Real>& L = lanes_[k / kBandBlock];
      FineBlock<Real>& F = fineLanes_[k / kBandBlock];
      OuterBlock<Real>& O = outerLanes_[k / kBandBlock];
      const auto l = k % kBandBlock;
      L.cx[l] = static_cast<Real>((patches.centre(i, 0) - frame.origin[0]) * inv);
      L.cy[l] = static_cast<Real>((patches.centre(i, 1) - frame.origin[1]) * inv);
      L.cz[l] = static_cast<Real>((patches.centre(i, 2) - frame.origin[2]) * inv);
      // Setup decides with the Real centres the loops use
      px[k] = static_cast<double>(L.cx[l]);
      py[k] = static_cast<double>(L.cy[l]);
      pz[k] = static_cast<double>(L.cz[l]);
      L.nx[l] = static_cast<Real>(patches.normal(i, 0));
      L.ny[l] = static_cast<Real>(patches.normal(i, 1));
      L.nz[l] = static_cast<Real>(patches.normal(i, 2));
      aop_[k] = static_cast<Real>(patches.area(i) * areaFactor);
      const double r = size(i);
      in2[k] = inner * inner * r * r;
      const double outer = radii.bandAt(r);
      ou2[k] = outer * outer * r * r;
      fi2[k] = fine * fine * r * r;
      // Contiguous: [in, fi) 6 points, [olo, mlo) 4 points, [mlo, ou) moments
      olo2[k] = std::max(in2[k], fi2[k]);
      mlo2[k] = std::max(olo2[k], std::min(mid * mid * r * r, ou2[k]));
      L.fineLo2[l] = static_cast<Real>(in2[k]);
      L.fineHi2[l] = static_cast<Real>(fi2[k]);
      L.outerLo2[l] = static_cast<Real>(olo2[k]);
      L.outerHi2[l] = static_cast<Real>(mlo2[k]);
      L.momentHi2[l] = static_cast<Real>(ou2[k]);
      double mm[6], trace;
      secondMoment(v.data(), mm, trace);
      for (size_t e = 0; e < 6; ++e) L.m[e][l] = static_cast<Real>(mm[e]);
      for (int p = 0; p < kBandPoints; ++p) {
        double q[3];
        bandPoint(v.data(), p, q);
        for (int d = 0; d < 3; ++d) F.q[3 * p + d][l] = static_cast<Real>(q[d]);
      }
      for (int p = 0; p < kOuterPoints; ++p) {
        double q[3];
        outerPoint(v.data(), p, q);
        for (int d = 0; d < 3; ++d) O.o[3 * p + d][l] = static_cast<Real>(q[d]);
      }
    }
    // Padding lanes: far from every receiver (the frame spans [-1, 1]),
    // normals 0 (kernel 0) and both ranges empty
    for (Index s = n; s < nBlocks * kBandBlock; ++s) {
      const auto k = static_cast<size_t>(s);
      LaneBlock<Real>& L = lanes_[k / kBandBlock];
      FineBlock<Real>& F = fineLanes_[k / kBandBlock];
      OuterBlock<Real>& O = outerLanes_[k / kBandBlock];
      const auto l = k % kBandBlock;
      L.cx[l] = L.cy[l] = L.cz[l] = Real(1e3);
      L.nx[l] = L.ny[l] = L.nz[l] = Real(0);
      L.fineLo2[l] = L.outerLo2[l] = L.outerHi2[l] = Real(INFINITY);
      L.fineHi2[l] = L.momentHi2[l] = Real(0);
      for (auto& a : L.m) a[l] = Real(0);
      for (auto& a : O.o) a[l] = Real(1e3);
      for (auto& a : F.q) a[l] = Real(1e3);
    }
    // Blocks and superblocks
    for (Index b0 = 0; b0 < n; b0 += kBandBlock) {
      Block b;
      b.begin = b0;
      b.end = std::min(n, b0 + kBandBlock);
      const Index first = order_[static_cast<size_t>(b0)];
      const double pn[3] = {patches.normal(first, 0), patches.normal(first, 1), patches.normal(first, 2)};
      const auto k0 = static_cast<size_t>(b0);
      const double off = pn[0] * px[k0] + pn[1] * py[k0] + pn[2] * pz[k0];
      b.planar = true;
      if (byShape) b.shape = patches.shape[static_cast<size_t>(first)];
      for (Index s = b.begin; s < b.end; ++s) {
        const auto k = static_cast<size_t>(s);
        const Index i = order_[k];
        if (byShape && patches.shape[static_cast<size_t>(i)] != b.shape) b.shape = kSeveralShapes;
        b.centres.add(px[k], py[k], pz[k]);
        const auto& v = vert[k];
        for (int cc = 0; cc < 3; ++cc) {
          b.vertices.add(v[static_cast<size_t>(3 * cc)], v[static_cast<size_t>(3 * cc + 1)], v[static_cast<size_t>(3 * cc + 2)]);
          const double h = pn[0] * v[static_cast<size_t>(3 * cc)] + pn[1] * v[static_cast<size_t>(3 * cc + 1)] + pn[2] * v[static_cast<size_t>(3 * cc + 2)] - off;
          if (std::abs(h) > kPlanarTolerance) b.planar = false;
        }
        for (int d = 0; d < 3; ++d) {
          if (std::abs(patches.normal(i, d) - pn[d]) > kPlanarTolerance) b.planar = false;
        }
        b.maxOuter2 = std::max(b.maxOuter2, ou2[k]);
        b.minInner2 = std::min(b.minInner2, in2[k]);
        b.minOuter2 = std::min(b.minOuter2, ou2[k]);
        b.maxMomentLo2 = std::max(b.maxMomentLo2, mlo2[k]);
      }
      b.plane[0] = pn[0];
      b.plane[1] = pn[1];
      b.plane[2] = pn[2];
      b.plane[3] = off;
      blocks_.push_back(b);
    }
    for (size_t b0 = 0; b0 < blocks_.size(); b0 += kBlocksPerSuper) {
      Super sup;
      sup.first = b0;
      sup.last = std::min(blocks_.size(), b0 + kBlocksPerSuper);
      for (size_t b = sup.first; b < sup.last; ++b) {
        sup.centres.add(blocks_[b].centres);
        sup.maxOuter2 = std::max(sup.maxOuter2, blocks_[b].maxOuter2);
      }
      supers_.push_back(sup);
    }
    // Each receiver's visits (indices only; an apply does no traversal),
    // and the band's pairs
    tileVisits_.resize(static_cast<size_t>(nBlocks));
    visitEnd_.resize(un);
    Index count = 0, zeroByShape = 0;
    const double lo = 1.0 - kRangeSlack, hi = 1.0 + kRangeSlack;
    // Receivers in tiles of kBandBlock (the blocks of sources, sorted the
    // same way): a tile's candidate blocks once, box against box; each
    // receiver tests only those.
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : count, zeroByShape)
    for (Index t = 0; t < nBlocks; ++t) {
      auto& mine = tileVisits_[static_cast<size_t>(t)];
      const Index s0 = t * kBandBlock, s1 = std::min(n, (t + 1) * kBandBlock);
      // A tile with none of this share's receivers: no visits, no search
      Index owned = 0;
      for (Index s = s0; s < s1; ++s) owned += owns(order_[static_cast<size_t>(s)]) ? 1 : 0;
      if (owned == 0) {
        for (Index s = s0; s < s1; ++s) visitEnd_[static_cast<size_t>(s)] = 0;
        continue;
      }
      std::vector<size_t> candidates;
      tileCandidates(blocks_[static_cast<size_t>(t)].centres, candidates);
      // A tile of one shape drops the blocks of a shape it cannot face
      // before any receiver looks at them (on scene A, a sphere's own
      // blocks: all of its band, and most of the band's setup at 1e6)
      const int tileShape = byShape ? blocks_[static_cast<size_t>(t)].shape : kSeveralShapes;
      if (tileShape >= 0) {
        std::erase_if(candidates, [&](size_t bi) {
          const Block& b = blocks_[bi];
          if (!facing->cannotFace(tileShape, b.shape)) return false;
          zeroByShape += owned * (b.end - b.begin);
          return true;
        });
      }
      // Reserved for the most visits the tile can have: pages beyond its
      // use are never touched (page faults cost more than the traversal)
      mine.reserve(candidates.size() * static_cast<size_t>(kBandBlock));
      for (Index s = s0; s < s1; ++s) {
        const auto k = static_cast<size_t>(s);
        // Another share's receiver: no visits (an empty range of the list)
        if (!owns(order_[k])) {
          visitEnd_[k] = static_cast<std::uint32_t>(mine.size());
          continue;
        }
        const std::array<double, 3> p = {px[k], py[k], pz[k]};
        const double nr[3] = {patches.normal(order_[static_cast<size_t>(s)], 0),
                              patches.normal(order_[static_cast<size_t>(s)], 1),
                              patches.normal(order_[static_cast<size_t>(s)], 2)};
        const double p0 = p[0], p1 = p[1], p2 = p[2];
        const int shape = byShape ? patches.shape[static_cast<size_t>(order_[static_cast<size_t>(s)])]
                                  : kSeveralShapes;
        for (size_t bi : candidates) {
          const Block& b = blocks_[bi];
          const double near2 = b.centres.near2(p.data()), far2 = b.centres.far2(p.data());
          if (!mayHavePairs(b, near2, far2, p.data(), nr)) continue;
          // Sources of a shape the receiver's cannot face: every rule is 0 (up to
          // the slack of visibility/shape_geometry.hpp): counted as
          // candidates, neither visited nor tested pair by pair
          if (byShape && facing->cannotFace(shape, b.shape)) {
            zeroByShape += b.end - b.begin;
            continue;
          }
          // Wholly inside the moment range (most blocks of a wide band):
          // no per-pair test
          if (near2 >= hi * b.maxMomentLo2 && far2 < lo * b.minOuter2) {
            count += b.end - b.begin;
            mine.push_back(static_cast<std::uint32_t>(bi) << kVisitShift | kMomentLoop);
            continue;
          }
          int inBand = 0, inFine = 0, inOuter = 0, inMoment = 0;
          const size_t j0 = bi * static_cast<size_t>(kBandBlock);
          const double* __restrict bx = px.data() + j0;
          const double* __restrict by = py.data() + j0;
          const double* __restrict bz = pz.data() + j0;
          const double* __restrict bin = in2.data() + j0;
          const double* __restrict bfi = fi2.data() + j0;
          const double* __restrict bol = olo2.data() + j0;
          const double* __restrict bml = mlo2.data() + j0;
          const double* __restrict bou = ou2.data() + j0;
#pragma omp simd reduction(+ : inBand, inFine, inOuter, inMoment)
          for (size_t j = 0; j < static_cast<size_t>(kBandBlock); ++j) {
            const double dx = bx[j] - p0, dy = by[j] - p1, dz = bz[j] - p2;
            const double r2 = dx * dx + dy * dy + dz * dz;
            inBand += (r2 >= bin[j]) & (r2 < bou[j]);
            inFine += (r2 >= lo * bin[j]) & (r2 < hi * bfi[j]);
            inOuter += (r2 >= lo * bol[j]) & (r2 < hi * bml[j]);
            inMoment += (r2 >= lo * bml[j]) & (r2 < hi * bou[j]);
          }
          count += inBand;
          const std::uint32_t loops = (inFine > 0 ? kFineLoop : 0u) |
                                      (inOuter > 0 ? kOuterLoop : 0u) |
                                      (inMoment > 0 ? kMomentLoop : 0u);
          if (loops != 0) mine.push_back(static_cast<std::uint32_t>(bi) << kVisitShift | loops);
        }
        visitEnd_[static_cast<size_t>(s)] = static_cast<std::uint32_t>(mine.size());
      }
    }
    recv_.resize(un);
    for (size_t s = 0; s < un; ++s) {
      const LaneBlock<Real>& L = lanes_[s / kBandBlock];
      const auto l = s % kBandBlock;
      recv_[s] = {L.cx[l], L.cy[l], L.cz[l], L.nx[l], L.ny[l], L.nz[l]};
    }
    pairs_ = count;
    candidatesZeroByShape_ = zeroByShape;
    seconds_ = timer.seconds();
  }

  void addTo(const RgbField& x, RgbField& y) const override {
    const Index n = static_cast<Index>(order_.size());
    std::vector<WeightBlock<Real>> w(lanes_.size());
    for (auto& b : w) {
      std::fill(std::begin(b.r), std::end(b.r), Real(0));
      std::fill(std::begin(b.g), std::end(b.g), Real(0));
      std::fill(std::begin(b.b), std::end(b.b), Real(0));
    }
    for (Index s = 0; s < n; ++s) {
      const auto k = static_cast<size_t>(s);
      const Index i = order_[k];
      WeightBlock<Real>& b = w[k / kBandBlock];
      const auto l = k % kBandBlock;
      b.r[l] = static_cast<Real>(aop_[k] * x(i, 0));
      b.g[l] = static_cast<Real>(aop_[k] * x(i, 1));
      b.b[l] = static_cast<Real>(aop_[k] * x(i, 2));
    }
#pragma omp parallel for schedule(dynamic, 64)
    for (Index s = 0; s < n; ++s) {
      const auto k = static_cast<size_t>(s);
      if (!owns(order_[k])) continue;  // another share's row: left as it is
      const Receiver& rc = recv_[k];
      alignas(64) Real acc[3][kBandBlock] = {};
      const std::uint32_t* visits = tileVisits_[k / kBandBlock].data();
      for (std::uint32_t v = k % kBandBlock == 0 ? 0 : visitEnd_[k - 1]; v < visitEnd_[k]; ++v) {
        const std::uint32_t visit = visits[v];
        const size_t bi = visit >> kVisitShift;
        if (visit & kFineLoop) fineGather(lanes_[bi], fineLanes_[bi], w[bi], rc, acc);
        if (visit & kOuterLoop) outerGather(lanes_[bi], outerLanes_[bi], w[bi], rc, acc);
        if (visit & kMomentLoop) momentGather(lanes_[bi], w[bi], rc, acc);
      }
      double sum[3] = {0, 0, 0};
      for (int ch = 0; ch < 3; ++ch) {
        for (Index l = 0; l < kBandBlock; ++l) sum[ch] += acc[ch][l];
      }
      const Index i = order_[k];
      y(i, 0) += sum[0];
      y(i, 1) += sum[1];
      y(i, 2) += sum[2];
    }
  }

  Index pairs() const override { return pairs_; }
  Index candidatesZeroByShape() const override { return candidatesZeroByShape_; }
  std::size_t bytes() const override {
    return order_.size() * (sizeof(Index) + sizeof(Real) + sizeof(Receiver) + sizeof(std::uint32_t)) +
           lanes_.size() * (sizeof(LaneBlock<Real>) + sizeof(FineBlock<Real>) + sizeof(OuterBlock<Real>)) +
           visits() * sizeof(std::uint32_t) + blocks_.size() * sizeof(Block) +
           supers_.size() * sizeof(Super);
  }
  double setupSeconds() const override { return seconds_; }

 private:
  std::size_t visits() const {
    std::size_t v = 0;
    for (const auto& t : tileVisits_) v += t.size();
    return v;
  }
  struct Super {
    size_t first = 0, last = 0;
    Box centres;
    double maxOuter2 = 0;
  };
  struct Receiver {
    Real x, y, z, nx, ny, nz;
  };

  // Whether patch i is one of the receivers this band corrects.
  bool owns(Index i) const { return i >= begin_ && i < end_; }

  // The blocks some receiver with a centre in `tile` may have band pairs
  // with, into out.
  void tileCandidates(const Box& tile, std::vector<size_t>& out) const {
    out.clear();
    for (const Super& sup : supers_) {
      if (sup.centres.near2(tile) >= sup.maxOuter2) continue;
      for (size_t bi = sup.first; bi < sup.last; ++bi) {
        const Block& b = blocks_[bi];
        if (b.centres.near2(tile) >= b.maxOuter2) continue;  // all beyond the band
        if (b.planar && tile.aboveMax(b.plane, b.plane[3]) <= kPlanarTolerance) continue;
        out.push_back(bi);
      }
    }
  }

  // Whether a receiver at p with normal nr may have band pairs with b
  // (near2, far2: squared distances from p to b's centre box and its
  // farthest corner).
  static bool mayHavePairs(const Block& b, double near2, double far2, const double p[3],
                           const double nr[3]) {
    if (near2 >= b.maxOuter2) return false;  // all beyond the band
    if (far2 < b.minInner2) return false;    // all in the exact band
    if (b.vertices.ahead(p, nr) <= 0.0) return false;     // behind the receiver
    // On or behind the block's plane: cos_j <= 0
    return !(b.planar && b.plane[0] * p[0] + b.plane[1] * p[1] + b.plane[2] * p[2] - b.plane[3] <=
                             kPlanarTolerance);
  }

  // The band's kernel over one block: (6-point quadrature - point) where
  // the pair is in [inner, fine), 0 elsewhere; branch-free so that it
  // vectorises.
  static void fineGather(const LaneBlock<Real>& b, const FineBlock<Real>& f,
                         const WeightBlock<Real>& w, const Receiver& rc,
                         Real (&acc)[3][kBandBlock]) {
    const Real xi = rc.x, yi = rc.y, zi = rc.z, ni0 = rc.nx, ni1 = rc.ny, ni2 = rc.nz;
    constexpr Real w0 = static_cast<Real>(kBandRule[0].w), w3 = static_cast<Real>(kBandRule[3].w);
#pragma omp simd aligned(acc : 64)
    for (Index j = 0; j < kBandBlock; ++j) {
      const Real dx = b.cx[j] - xi, dy = b.cy[j] - yi, dz = b.cz[j] - zi;
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real mj0 = b.nx[j], mj1 = b.ny[j], mj2 = b.nz[j];
      Real quadA = 0, quadB = 0;
      for (int m = 0; m < 3; ++m) {
        quadA += pointKernel(f.q[3 * m][j] - xi, f.q[3 * m + 1][j] - yi, f.q[3 * m + 2][j] - zi,
                             ni0, ni1, ni2, mj0, mj1, mj2);
        quadB += pointKernel(f.q[9 + 3 * m][j] - xi, f.q[9 + 3 * m + 1][j] - yi,
                             f.q[9 + 3 * m + 2][j] - zi, ni0, ni1, ni2, mj0, mj1, mj2);
      }
      const Real point = pointKernel(dx, dy, dz, ni0, ni1, ni2, mj0, mj1, mj2);
      const Real g = w0 * quadA + w3 * quadB - point;
      const Real band = (r2 >= b.fineLo2[j] && r2 < b.fineHi2[j]) ? g : Real(0);
      acc[0][j] += band * w.r[j];
      acc[1][j] += band * w.g[j];
      acc[2][j] += band * w.b[j];
    }
  }

  // The 4-point part: (4-point quadrature - point) where the pair is in
  // [max(inner, fine), mid); the centroid's kernel serves both rules, so
  // 4 evaluations a pair.
  static void outerGather(const LaneBlock<Real>& b, const OuterBlock<Real>& ob,
                          const WeightBlock<Real>& w, const Receiver& rc,
                          Real (&acc)[3][kBandBlock]) {
    const Real xi = rc.x, yi = rc.y, zi = rc.z, ni0 = rc.nx, ni1 = rc.ny, ni2 = rc.nz;
    constexpr Real wq = static_cast<Real>(kOuterWeight);
    constexpr Real wc = static_cast<Real>(kOuterCentreWeight - 1.0);  // minus the point rule
#pragma omp simd aligned(acc : 64)
    for (Index j = 0; j < kBandBlock; ++j) {
      const Real dx = b.cx[j] - xi, dy = b.cy[j] - yi, dz = b.cz[j] - zi;
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real mj0 = b.nx[j], mj1 = b.ny[j], mj2 = b.nz[j];
      const Real quad =
          pointKernel(ob.o[0][j] - xi, ob.o[1][j] - yi, ob.o[2][j] - zi, ni0, ni1, ni2, mj0, mj1, mj2) +
          pointKernel(ob.o[3][j] - xi, ob.o[4][j] - yi, ob.o[5][j] - zi, ni0, ni1, ni2, mj0, mj1, mj2) +
          pointKernel(ob.o[6][j] - xi, ob.o[7][j] - yi, ob.o[8][j] - zi, ni0, ni1, ni2, mj0, mj1, mj2);
      const Real point = pointKernel(dx, dy, dz, ni0, ni1, ni2, mj0, mj1, mj2);
      const Real g = wq * quad + wc * point;
      const Real band = (r2 >= b.outerLo2[j] && r2 < b.outerHi2[j]) ? g : Real(0);
      acc[0][j] += band * w.r[j];
      acc[1][j] += band * w.g[j];
      acc[2][j] += band * w.b[j];
    }
  }

  // The moment part: (moment rule - point) = 1/2 H : M where the pair is
  // in [mid, outer): one kernel's worth of arithmetic and a symmetric 3x3
  // product a pair, one division.
  static void momentGather(const LaneBlock<Real>& b, const WeightBlock<Real>& w,
                           const Receiver& rc, Real (&acc)[3][kBandBlock]) {
    const Real xi = rc.x, yi = rc.y, zi = rc.z, ni0 = rc.nx, ni1 = rc.ny, ni2 = rc.nz;
#pragma omp simd aligned(acc : 64)
    for (Index j = 0; j < kBandBlock; ++j) {
      const Real dx = b.cx[j] - xi, dy = b.cy[j] - yi, dz = b.cz[j] - zi;
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real g = momentCorrection(dx, dy, dz, ni0, ni1, ni2, b.nx[j], b.ny[j], b.nz[j],
                                      b.m[0][j], b.m[1][j], b.m[2][j], b.m[3][j], b.m[4][j],
                                      b.m[5][j], b.m[0][j] + b.m[3][j] + b.m[5][j]);
      const Real band = (r2 >= b.outerHi2[j] && r2 < b.momentHi2[j]) ? g : Real(0);
      acc[0][j] += band * w.r[j];
      acc[1][j] += band * w.g[j];
      acc[2][j] += band * w.b[j];
    }
  }

  Index begin_, end_;         // the receivers corrected: patches [begin_, end_)
  std::vector<Index> order_;  // sorted index -> patch
  std::vector<Real> aop_;     // A_j / (pi scale^2), sorted
  std::vector<Receiver> recv_;
  std::vector<LaneBlock<Real>> lanes_;
  std::vector<FineBlock<Real>> fineLanes_;
  std::vector<OuterBlock<Real>> outerLanes_;
  std::vector<Block> blocks_;
  std::vector<Super> supers_;
  // Receiver s's visits (block << kVisitShift | loops) are entries
  // [visitEnd_[s - 1], visitEnd_[s]) of its tile's list (from 0 for a
  // tile's first receiver)
  std::vector<std::vector<std::uint32_t>> tileVisits_;
  std::vector<std::uint32_t> visitEnd_;
  Index pairs_ = 0, candidatesZeroByShape_ = 0;
  double seconds_ = 0;
};

}  // namespace

// Measured by tests/test_triangle_quadrature.cpp (largest over 500 random
// non-sliver triangles per distance, both cosines >= 0.2): C = 0.061-0.070
// at d = 2-16 sizes (the 6-point rule's 0.006, the point rule's 0.43-0.46
// on the same triangles).
const double kOuterErrorConstant = 0.08;

// Measured by tests/test_triangle_quadrature.cpp (same triangles):
// C = 0.098-0.127 at d = 2-16 sizes (mean 0.021 at every d: order 3).
const double kMomentErrorConstant = 0.14;

double nearFineRadius(const FormFactorOptions& options) {
  const NearRadii radii = nearRadii(options);
  if (options.threshold > 0.0 || radii.band <= radii.exact) return radii.band;
  return std::clamp(std::pow(kOuterErrorConstant / options.nearTol, 0.25), radii.exact, radii.band);
}

double nearMomentRadius(const FormFactorOptions& options) {
  const NearRadii radii = nearRadii(options);
  const double fine = nearFineRadius(options);
  if (options.threshold > 0.0 || radii.band <= radii.exact) return radii.band;
  return std::clamp(std::pow(kMomentErrorConstant / options.nearTol, 1.0 / 3.0), fine,
                    std::max(fine, radii.band));
}

std::unique_ptr<NearBand> makeNearBand(const Patches& patches, double inner, double fine,
                                       double mid, const NearRadii& outer, Precision precision,
                                       RowRange rows, const ShapeFacing* facing) {
  if (precision == Precision::Float) {
    return std::make_unique<NearBandImpl<float>>(patches, inner, fine, mid, outer, rows, facing);
  }
  return std::make_unique<NearBandImpl<double>>(patches, inner, fine, mid, outer, rows, facing);
}

}  // namespace radfmm
