// The closed-form point-to-triangle form factor (kernel/polygon_form_factor)
// against independent truths: the catalogued point-to-rectangle factor, a
// fine quadrature of the cosine kernel (for a triangle the receiver's
// tangent plane cuts), and the point rule (2) for far pairs, which it must
// approach as (size / distance)^2.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "kernel/form_factor.hpp"
#include "kernel/polygon_form_factor.hpp"

namespace radfmm {
namespace {

using Triangle = std::array<double, 9>;

// Howell's catalogue A-1 style factor from a point to a parallel rectangle
// a x b at distance c, the point below one corner, facing it:
// F = 1/(2 pi) [A / sqrt(1+A^2) atan(B / sqrt(1+A^2)) + B / sqrt(1+B^2) atan(A / sqrt(1+B^2))].
double pointToCornerRectangle(double a, double b, double c) {
  const double A = a / c, B = b / c;
  const double sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * std::numbers::pi);
}

// Midpoint quadrature of the cosine kernel max(0, n.d) max(0, -m.d) / (pi r^4)
// over the triangle, split into 4^levels similar sub-triangles.
double quadrature(const double x[3], const double n[3], const Triangle& t, int levels) {
  const double e1[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
  const double e2[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
  double m[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                 e1[0] * e2[1] - e1[1] * e2[0]};
  const double twiceArea = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
  for (double& c : m) c /= twiceArea;
  const int s = 1 << levels;  // sub-triangles per edge: s^2 in all
  const double subArea = 0.5 * twiceArea / (static_cast<double>(s) * s);
  double sum = 0.0;
  for (int i = 0; i < s; ++i) {
    for (int j = 0; j < s - i; ++j) {
      // Upward sub-triangle centroid, and the downward one beside it
      for (int down = 0; down < (j < s - i - 1 ? 2 : 1); ++down) {
        const double u = (down ? i + 2.0 / 3 : i + 1.0 / 3) / s;
        const double v = (down ? j + 2.0 / 3 : j + 1.0 / 3) / s;
        const double p[3] = {t[0] + u * e1[0] + v * e2[0], t[1] + u * e1[1] + v * e2[1],
                             t[2] + u * e1[2] + v * e2[2]};
        const double c[3] = {x[0], x[1], x[2]};
        sum += pointFormFactor(c, n, p, m, subArea);
      }
    }
  }
  return sum;
}

const double kOrigin[3] = {0, 0, 0};
const double kUp[3] = {0, 0, 1};

// The unit square at height c over the origin, split into two triangles
// facing down (counter-clockwise seen from below).
std::array<Triangle, 2> squareAbove(double a, double b, double c) {
  return {Triangle{0, 0, c, 0, b, c, a, b, c}, Triangle{0, 0, c, a, b, c, a, 0, c}};
}

TEST(PolygonFormFactor, MatchesThePointToRectangleClosedForm) {
  // Exact up to rounding: the two triangles' contour integrals add up to the
  // rectangle's (their shared diagonal cancels); measured differences are
  // below 6e-17, so 1e-13 covers atan2 and summation rounding with margin.
  for (const auto& [a, b, c] : {std::array{1.0, 1.0, 1.0}, std::array{2.0, 0.5, 1.0},
                                std::array{0.1, 3.0, 0.01}, std::array{5.0, 5.0, 0.2}}) {
    double f = 0.0;
    for (const auto& t : squareAbove(a, b, c)) f += polygonFormFactor(kOrigin, kUp, t.data());
    EXPECT_NEAR(f, pointToCornerRectangle(a, b, c), 1e-13) << a << " x " << b << " at " << c;
  }
}

TEST(PolygonFormFactor, FacingAwayOrCoplanarGivesZero) {
  const Triangle facingUp = {0, 0, 1, 1, 0, 1, 0, 1, 1};  // front faces +z, away from the origin
  EXPECT_EQ(polygonFormFactor(kOrigin, kUp, facingUp.data()), 0.0);
  const Triangle coplanar = {1, 0, 0, 2, 0, 0, 1, 1, 0};  // in the receiver's own plane
  EXPECT_EQ(polygonFormFactor(kOrigin, kUp, coplanar.data()), 0.0);
  const Triangle below = {0, 0, -1, 1, 0, -1, 0, 1, -1};  // behind the receiver, facing it
  EXPECT_EQ(polygonFormFactor(kOrigin, kUp, below.data()), 0.0);
}

TEST(PolygonFormFactor, ClippedTriangleMatchesQuadratureOfItsFrontPart) {
  // A wall triangle standing on the receiver's plane and reaching below it:
  // only the part above z = 0 counts. Quadrature with 4^10 sub-triangles has
  // an O(h^2) error (measured 5.8e-6, 1.5e-6, 3.5e-7, 8.8e-8 relative at
  // levels 7 to 10: 4x per level, so the closed form is the limit); the bound
  // is 1e-6 relative.
  const double n[3] = {0, 0, 1};
  const Triangle wall = {1, -1, -0.6, 1, 0, 0.9, 1, 1, -0.4};  // plane x = 1, facing -x
  const double exact = polygonFormFactor(kOrigin, n, wall.data());
  const double numeric = quadrature(kOrigin, n, wall, 10);
  EXPECT_GT(exact, 0.01);
  EXPECT_NEAR(exact, numeric, 1e-6 * numeric);
  // Tilted receiver whose tangent plane cuts the triangle obliquely
  const double tilted[3] = {0.6, 0.0, 0.8};
  const Triangle facing = {2, -1, -1, 2, 0, 1.5, 2, 1, -1};
  const double e2 = polygonFormFactor(kOrigin, tilted, facing.data());
  const double q2 = quadrature(kOrigin, tilted, facing, 10);
  EXPECT_NEAR(e2, q2, 1e-6 * q2);  // measured 1.3e-7
}

TEST(PolygonFormFactor, ApproachesThePointRuleAsSizeOverDistanceSquared) {
  // A triangle of size ~1 at distance d, tilted so both cosines are generic:
  // |exact - point| / point falls as (1/d)^2. Each doubling of d must cut it
  // by 4 within 10% (the next term is (1/d)^4; measured ratios 3.79, 3.90,
  // 3.96, 3.98), and C = rel * d^2 stays under 0.2 (measured 0.138 at d = 4
  // rising to 0.151 at d = 64 for this triangle).
  const double n[3] = {0.0, 0.6, 0.8};
  double previous = 0.0;
  for (double d : {4.0, 8.0, 16.0, 32.0, 64.0}) {
    const Triangle t = {0.3, -0.5, d, -0.4, 0.1, d - 0.1, 0.6, 0.4, d + 0.2};
    double c[3] = {(t[0] + t[3] + t[6]) / 3, (t[1] + t[4] + t[7]) / 3, (t[2] + t[5] + t[8]) / 3};
    const double e1[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
    const double e2[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
    double m[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    const double twiceArea = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    for (double& v : m) v /= twiceArea;
    // This triangle faces -z (towards the receiver) for the order given
    ASSERT_LT(m[2], 0.0);
    const double point = pointFormFactor(kOrigin, n, c, m, 0.5 * twiceArea);
    const double exact = polygonFormFactor(kOrigin, n, t.data());
    const double rel = std::abs(exact - point) / point;
    EXPECT_LT(rel * d * d, 0.2) << "d = " << d;
    if (previous > 0.0) {
      EXPECT_NEAR(previous / rel, 4.0, 0.4) << "d = " << d;
    }
    previous = rel;
  }
}

TEST(PolygonFormFactor, TinyAndSliverTrianglesStayAccurate) {
  // Scale-free: a triangle of size 1e-6 at distance 1e-5 gives the factor of
  // the same triangle scaled by 1e6 (relative 1e-12: atan2 keeps the tiny
  // angles accurate, acos would lose ~half the digits); a sliver of aspect
  // 1e6 matches quadrature (4^8 similar slivers; its O(h^2) error measured
  // 2.4e-6 relative, bound 1e-5). Measured tiny-vs-big: 1.4e-16.
  const Triangle big = {-1, -1, 10, -1, 1, 10, 1, 0, 10};
  Triangle tiny = big;
  for (double& v : tiny) v *= 1e-6;
  const double fBig = polygonFormFactor(kOrigin, kUp, big.data());
  const double fTiny = polygonFormFactor(kOrigin, kUp, tiny.data());
  EXPECT_NEAR(fTiny, fBig, 1e-12 * fBig);
  const Triangle sliver = {-1, 0, 1, 0, 1e-6, 1, 1, 0, 1};
  const double fs = polygonFormFactor(kOrigin, kUp, sliver.data());
  EXPECT_GT(fs, 0.0);
  EXPECT_NEAR(fs, quadrature(kOrigin, kUp, sliver, 8), 1e-5 * fs);
}

}  // namespace
}  // namespace radfmm
