// A leaf's weights for all rows at once (methods/leaf_weights.hpp) against
// cubeWeights and flatRowWeights row by row: the same products and sums,
// vectorised across the rows, where the compiler may contract them into
// fused multiply-adds differently. Weights are of order 1: measured at
// most 4.4e-16 apart in double (orders 5 and 8) and 2.4e-7 in float (two
// ulps); bounds 1e-14 and 1e-6.

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "methods/chebyshev.hpp"
#include "methods/flat_leaves.hpp"
#include "methods/leaf_weights.hpp"

namespace radfmm {
namespace {

template <typename Real>
void checkLeafWeights(int order, double bound, const char* property) {
  const ChebyshevBasis basis(order);
  const int p = basis.order(), q = p * p;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // More rows than one block of the recurrence (64), and not a multiple of it
  constexpr Index kRows = 150;
  double worst = 0.0;
  for (const bool moments : {false, true}) {
    LeafRows<Real> rows;
    rows.moments = moments;
    for (auto& xi : rows.xi) {
      xi.resize(kRows);
      for (Real& v : xi) v = static_cast<Real>(unit(rng));
    }
    rows.xi[0][3] = Real(-1), rows.xi[1][4] = Real(1);  // the cube's faces
    for (auto& m : rows.m) {
      m.resize(moments ? kRows : 0);
      for (Real& v : m) v = static_cast<Real>(0.05 * unit(rng));
    }
    for (int flatAxis = -1; flatAxis < 3; ++flatAxis) {
      SCOPED_TRACE(::testing::Message() << "flat axis " << flatAxis << " moments " << moments);
      std::vector<Real> scratch;
      LeafWeightMatrix<Real> w;
      leafRowWeights(basis, rows, flatAxis, scratch, w);
      const Index cols = flatAxis < 0 ? basis.points() : (moments ? 3 * q : q);
      ASSERT_EQ(w.rows(), kRows);
      ASSERT_EQ(w.cols(), cols);
      std::vector<Real> one(static_cast<size_t>(basis.points()) * 3);
      for (Index r = 0; r < kRows; ++r) {
        const auto i = static_cast<size_t>(r);
        const Real xi[3] = {rows.xi[0][i], rows.xi[1][i], rows.xi[2][i]};
        Real m[6];
        for (size_t e = 0; e < 6; ++e) m[e] = moments ? rows.m[e][i] : Real(0);
        const Real* moment = moments ? m : nullptr;
        if (flatAxis < 0) {
          basis.cubeWeights(xi, moment, one.data());
        } else {
          flatRowWeights(basis, flatAxis, xi, moment, one.data());
        }
        for (Index c = 0; c < cols; ++c) {
          const double diff = std::abs(static_cast<double>(w(r, c)) -
                                       static_cast<double>(one[static_cast<size_t>(c)]));
          worst = std::max(worst, diff);
          ASSERT_LE(diff, bound) << "row " << r << ", column " << c;
        }
      }
    }
  }
  ::testing::Test::RecordProperty(property, fmt::format("{:.3g}", worst));
}

TEST(LeafWeights, AllRowsAtOnceMatchRowByRowInDouble) {
  checkLeafWeights<double>(5, 1e-14, "worst_double_order5");
  checkLeafWeights<double>(8, 1e-14, "worst_double_order8");
}

TEST(LeafWeights, AllRowsAtOnceMatchRowByRowInFloat) {
  checkLeafWeights<float>(5, 1e-6, "worst_float_order5");
  checkLeafWeights<float>(8, 1e-6, "worst_float_order8");
}

}  // namespace
}  // namespace radfmm
