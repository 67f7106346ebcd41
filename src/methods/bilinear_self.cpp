#include "methods/bilinear_self.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "boxes/normal_split.hpp"
#include "kernel/triangle_quadrature.hpp"

namespace radfmm {

namespace {

// The least singular value of the 3 x 2 matrix [a b]
double leastSingularValue(const Vec3& a, const Vec3& b) {
  const double aa = a.squaredNorm(), bb = b.squaredNorm(), ab = a.dot(b);
  const double smallest = 0.5 * (aa + bb - std::hypot(aa - bb, 2.0 * ab));
  return std::sqrt(std::max(0.0, smallest));
}

}  // namespace

double bilinearSelfBound(const BilinearGrid& grid, const Patches& patches) {
  const auto& c = grid.corners;
  const Vec3 e1 = c[1] - c[0], e3 = c[3] - c[0], tw = grid.twist();
  const double du = 1.0 / grid.u, dv = 1.0 / grid.v;
  const double twist = tw.norm(), cellTwist = twist * du * dv;
  // The per-cell Jacobian's least singular value over the square: at the
  // nearest corner, less the change of [tw t / u, tw s / v] within half a
  // side of it (its Frobenius norm)
  double sigma = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= 1; ++s) {
    for (int t = 0; t <= 1; ++t) {
      sigma = std::min(sigma, leastSingularValue((e1 + t * tw) * du, (e3 + s * tw) * dv));
    }
  }
  sigma -= 0.5 * twist * std::hypot(du, dv);
  // The normals P_s x P_t = e1 x e3 + U e1 x tw + V tw x e3 at a corner
  // (U, V): their least length over the square, and their change per cell
  const Vec3 m0 = e1.cross(e3), mU = e1.cross(tw), mV = tw.cross(e3);
  double mMin = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= 1; ++s) {
    for (int t = 0; t <= 1; ++t) mMin = std::min(mMin, (m0 + s * mU + t * mV).norm());
  }
  mMin -= 0.5 * (mU.norm() + mV.norm());
  if (!(sigma > 0.0) || !(mMin > 0.0)) return std::numeric_limits<double>::infinity();
  // Over the grid's triangles: the largest area and second-moment trace,
  // the least size (longest edge) and edge, and the range of n_i.tw
  double areaMax = 0.0, traceMax = 0.0, sizeMin = std::numeric_limits<double>::infinity(),
         legMin = sizeMin, ntLo = sizeMin, ntHi = -sizeMin;
  for (Index k = grid.first; k < grid.first + grid.triangles(); ++k) {
    areaMax = std::max(areaMax, patches.area(k));
    double v[9], m[6], trace;
    for (int d = 0; d < 9; ++d) v[d] = patches.vertices(k, d);
    secondMoment(v, m, trace);
    traceMax = std::max(traceMax, trace);
    const Vec3 p0(v[0], v[1], v[2]), p1(v[3], v[4], v[5]), p2(v[6], v[7], v[8]);
    const double e0 = (p1 - p0).norm(), e1n = (p2 - p1).norm(), e2 = (p0 - p2).norm();
    sizeMin = std::min(sizeMin, std::max({e0, e1n, e2}));
    legMin = std::min({legMin, e0, e1n, e2});
    const double nt = patches.normal.row(k).dot(tw);
    ntLo = std::min(ntLo, nt);
    ntHi = std::max(ntHi, nt);
  }
  // The moment term is 0 closer than kMomentRampInner source sizes (the
  // ramp of the moment base; the rules' own moment radius is farther, past
  // the exact radius)
  const double momentReach = kMomentRampInner * sizeMin;
  // Rounding (bilinear_self.hpp): the vertices' error, and 1e-12 of the
  // grid's diameter or of its distance from the origin, whichever is larger
  // (the centres' and the kernel frame's rounding scale with position)
  double farthest = 0.0;
  for (const Vec3& corner : c) farthest = std::max(farthest, corner.norm());
  const double rounding = 1e-12 * std::max(grid.diameter(), farthest), vertex = grid.vertexError;
  // A vertex off by e turns a triangle's normal by at most 2 e / its shortest edge
  const double normalSlack = 4.0 * vertex / legMin + 1e-12;
  // One sign of n_i.tw over the grid: then a source cell at least 3
  // cells away along both axes on the side where the sign of p q is not
  // that sign is behind every receiver point's plane (a < 0 at every point
  // of it, bilinear_self.hpp), so every rule gives 0 there
  const double ntLeast = ntLo > 0.0 ? ntLo : (ntHi < 0.0 ? -ntHi : 0.0);
  const int sign = ntLo > 0.0 ? 1 : (ntHi < 0.0 ? -1 : 0);
  // The bound per source cell at offset (p, q) from the receiver's, both
  // its triangles (the other half only, for the receiver's own cell)
  const int su = 2 * grid.u - 1, sv = 2 * grid.v - 1;
  std::vector<double> cell(static_cast<size_t>(su) * static_cast<size_t>(sv), 0.0);
  const double otherHalf = 1.0 / (3.0 * std::numbers::sqrt2);
  for (int p = -(grid.u - 1); p < grid.u; ++p) {
    for (int q = -(grid.v - 1); q < grid.v; ++q) {
      const bool own = p == 0 && q == 0;
      const double P = std::abs(p) + 1.0, Q = std::abs(q) + 1.0;
      const double slack = 2.0 * vertex * (2.0 + P + Q) + rounding;
      // Behind: |a| >= |n_i.tw| / (u v) ((|p| - 1)(|q| - 1) - 1) >= 3 of them
      if (sign != 0 && std::abs(p) >= 3 && std::abs(q) >= 3 && sign * p * q < 0 &&
          3.0 * ntLeast * du * dv > slack) {
        continue;
      }
      const double rho = own ? otherHalf
                             : std::hypot(std::max(0.0, std::abs(p) - 2.0 / 3.0),
                                          std::max(0.0, std::abs(q) - 2.0 / 3.0));
      const double r = sigma * rho - cellTwist * (P * Q + 10.0 / 9.0) - 2.0 * vertex - rounding;
      if (!(r > 0.0)) return std::numeric_limits<double>::infinity();
      const double a = cellTwist * P * Q + slack;  // |a_ij| and |b_ij| at the centroids
      const double aPoint = cellTwist * (P * Q + 1.0) + slack;  // |a| at any point of j
      const double dn =
          std::min(2.0, 2.0 * (P * du * mU.norm() + Q * dv * mV.norm()) / mMin + normalSlack);
      const double r2 = r * r, rm = std::max(r, momentReach), rm2 = rm * rm;
      const double pair =
          kRuleWeightBound * aPoint * a / (r2 * r2) +
          a * traceMax * (14.0 * a / (rm2 * rm2 * rm2) + 4.0 * dn / (rm2 * rm2 * rm));
      cell[static_cast<size_t>(p + grid.u - 1) * static_cast<size_t>(sv) +
           static_cast<size_t>(q + grid.v - 1)] = (own ? 1.0 : 2.0) * pair;
    }
  }
  // Each receiver cell's sum over the cells the grid has, from the
  // table's 2-D prefix sums; the largest over the receiver cells
  std::vector<double> prefix(static_cast<size_t>(su + 1) * static_cast<size_t>(sv + 1), 0.0);
  const auto at = [&](int i, int j) -> double& {
    return prefix[static_cast<size_t>(i) * static_cast<size_t>(sv + 1) + static_cast<size_t>(j)];
  };
  for (int i = 0; i < su; ++i) {
    for (int j = 0; j < sv; ++j) {
      at(i + 1, j + 1) =
          cell[static_cast<size_t>(i) * static_cast<size_t>(sv) + static_cast<size_t>(j)] +
          at(i, j + 1) + at(i + 1, j) - at(i, j);
    }
  }
  // Inclusion-exclusion of prefix sums errs by at most a few (cells) eps
  // of the table's total (the recursion adds three terms a cell)
  const double prefixRounding = 16.0 * static_cast<double>(su) * static_cast<double>(sv) *
                                std::numeric_limits<double>::epsilon() * at(su, sv);
  double sum = 0.0;
  for (int i0 = 0; i0 < grid.u; ++i0) {
    for (int j0 = 0; j0 < grid.v; ++j0) {
      // Offsets p in [-i0, u - 1 - i0]: table rows u - 1 - i0 .. 2 u - 2 - i0
      const int r0 = grid.u - 1 - i0, r1 = 2 * grid.u - 1 - i0, c0 = grid.v - 1 - j0,
                c1 = 2 * grid.v - 1 - j0;
      sum = std::max(sum, at(r1, c1) - at(r0, c1) - at(r1, c0) + at(r0, c0));
    }
  }
  return (1.0 + 1e-12) * areaMax * std::numbers::inv_pi * (sum + prefixRounding);
}

ShapeFacing dropBilinearSelfPairs(ShapeFacing facing, const Patches& patches,
                                  const std::vector<double>& weightsById, double tolerance) {
  if (facing.shapes == 0 || !(tolerance > 0.0)) return facing;
  for (const BilinearGrid& g : bilinearGrids(patches)) {
    // A planar grid with itself is zero by its shape already
    if (g.shape >= facing.shapes || facing.cannotFace(g.shape, g.shape)) continue;
    // Its normal classes and its largest w; alone in those classes, so that
    // mlfmm's trees put it in nodes of its own, whose pairs with each other
    // ZeroByShape drops whole
    std::array<bool, kNormalClasses> own{};
    double w = 0.0;
    for (Index k = g.first; k < g.first + g.triangles(); ++k) {
      own[static_cast<size_t>(normalClass(patches.normal.row(k).transpose()))] = true;
      w = std::max(w, weightsById[static_cast<size_t>(k)]);
    }
    bool alone = true;
    for (Index k = 0; k < patches.size() && alone; ++k) {
      if (k >= g.first && k < g.first + g.triangles()) continue;
      alone = !own[static_cast<size_t>(normalClass(patches.normal.row(k).transpose()))];
    }
    if (!alone) continue;
    const double unit = bilinearSelfBound(g, patches);
    const double spend = unit * w;
    // w = 0 (black, not emitting) would spend nothing and hide any x applied there
    if (!(w > 0.0) || !(spend <= kDroppedSelfShare * tolerance)) continue;
    facing.never[static_cast<size_t>(g.shape * facing.shapes + g.shape)] = 1;
    facing.droppedSelf.push_back({g.shape, g.triangles(), unit, spend});
  }
  return facing;
}

}  // namespace radfmm
