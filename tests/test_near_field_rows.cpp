// The near field split by receiver rows (issue 13, part 4): under mpirun
// each rank builds and applies the near-field corrections (C and the
// quadrature band) for its own rows of direct only
// (parallel/distributed_rows.hpp). In one process, the shares' applies put
// together must give the whole operator's apply to the bit (each row is the
// same code over the same pairs in the same order, so there is no
// tolerance), leave every other row zero, and count the whole operator's
// pairs between them. tests/mpi/mpi_test.sh checks the same over 2 real
// ranks, end to end.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "methods/direct.hpp"
#include "methods/near_field_correction.hpp"
#include "parallel/mpi_session.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::cachedScene;
using testing::testField;

// Scene B at N = 1500: its near field is large (near_exact_pairs and
// near_band_pairs in the thousands) and every share of 3 has rows it
// corrects (checked below, so that a share dropping its corrections fails).
constexpr Index kN = 1500;
constexpr int kShares = 3;

void checkShares(const FormFactorOptions& rule, Precision precision, bool band) {
  const Patches& p = cachedScene("b.json", kN).patches;
  const RgbField x = testField(p.size());
  auto whole = withNearField(makeDirectOperator(p, precision), p, rule, precision);
  const RgbField all = applyOnce(*whole, x);
  const RgbField point = applyOnce(*makeDirectOperator(p, precision), x);
  const nlohmann::json wholeCounts = whole->parameters();
  ASSERT_GT(wholeCounts["near_exact_pairs"].get<long long>(), 0);
  if (band) {
    ASSERT_GT(wholeCounts["near_band_pairs"].get<long long>(), 0);
  }

  long long exactPairs = 0, bandPairs = 0, nearPairs = 0;
  const std::vector<Index> starts = rowStarts(p.size(), kShares);
  for (int s = 0; s < kShares; ++s) {
    const RowRange rows{starts[static_cast<size_t>(s)], starts[static_cast<size_t>(s) + 1]};
    auto share = withNearField(makeDirectOperator(p, precision, rows), p, rule, precision, rows);
    const RgbField y = applyOnce(*share, x);
    ASSERT_EQ(y.rows(), p.size());
    double corrected = 0.0;  // the largest near-field correction in the share's rows
    for (Index i = 0; i < p.size(); ++i) {
      const bool own = i >= rows.begin && i < rows.end;
      for (int c = 0; c < 3; ++c) {
        // Exactly: the same sums in the same order (the result file of a
        // 2-rank run is compared byte for byte)
        ASSERT_EQ(y(i, c), own ? all(i, c) : 0.0)
            << "share " << s << ", row " << i << ", colour " << c;
        if (own) corrected = std::max(corrected, std::abs(all(i, c) - point(i, c)));
      }
    }
    // Values are O(0.1-1) (testField in [0.2, 1], row sums <= 1); a
    // correction above 1e-4 is far above float rounding of the point sum
    EXPECT_GT(corrected, 1e-4) << "share " << s << " has no near-field correction to check";
    const nlohmann::json counts = share->parameters();
    exactPairs += counts["near_exact_pairs"].get<long long>();
    nearPairs += counts["near_pairs"].get<long long>();
    if (band) bandPairs += counts["near_band_pairs"].get<long long>();
  }
  EXPECT_EQ(exactPairs, wholeCounts["near_exact_pairs"].get<long long>());
  EXPECT_EQ(nearPairs, wholeCounts["near_pairs"].get<long long>());
  if (band) {
    EXPECT_EQ(bandPairs, wholeCounts["near_band_pairs"].get<long long>());
  }
}

TEST(NearFieldRows, SharesOfTheDefaultRuleMakeTheWholeApplyExactlyInFloat) {
  checkShares(FormFactorOptions{}, Precision::Float, true);
}

TEST(NearFieldRows, SharesOfTheDefaultRuleMakeTheWholeApplyExactlyInDouble) {
  checkShares(FormFactorOptions{}, Precision::Double, true);
}

TEST(NearFieldRows, SharesOfTheFixedThresholdRuleMakeTheWholeApplyExactly) {
  FormFactorOptions rule;
  rule.threshold = kDefaultPolygonThreshold;  // exact below it, no band
  checkShares(rule, Precision::Float, false);
}

TEST(NearFieldRows, AShareWithNoRowsCorrectsNothing) {
  // More ranks than patches leave a rank no rows: its C and band are empty
  // (an empty row list elsewhere means every row)
  const Patches& p = cachedScene("b.json", kN).patches;
  const RowRange none{p.size() / 2, p.size() / 2};
  auto op = withNearField(makeDirectOperator(p, Precision::Float, none), p, FormFactorOptions{},
                          Precision::Float, none);
  const RgbField y = applyOnce(*op, testField(p.size()));
  EXPECT_EQ(y.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(op->parameters()["near_exact_pairs"].get<long long>(), 0);
  EXPECT_EQ(op->parameters()["near_band_pairs"].get<long long>(), 0);
}

}  // namespace
}  // namespace radfmm
