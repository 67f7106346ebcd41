// The box structure (method.md, section 2): sorting, neighbourhoods, and
// index ranges over box-ordered arrays.

#include <gtest/gtest.h>

#include <set>

#include "boxes/box_grid.hpp"
#include "scene/random_patches.hpp"

namespace radfmm {
namespace {

TEST(BoxGrid, EveryPatchSitsInItsBoxAndBoxesAreSorted) {
  const Patches p = randomPatches(3000, 21);
  for (int k : {1, 2, 5, 9}) {
    const BoxGrid g = makeBoxGrid(p.centre, k);
    ASSERT_EQ(g.begin.back(), p.size());
    std::set<Index> seen(g.order.begin(), g.order.end());
    EXPECT_EQ(static_cast<Index>(seen.size()), p.size()) << "order is a permutation";
    for (int b = 0; b < g.boxes(); ++b) {
      EXPECT_GT(g.patchesIn(b), 0) << "only non-empty boxes are kept";
      for (Index s = g.begin[b]; s < g.begin[b + 1]; ++s) {
        const Index id = g.order[static_cast<size_t>(s)];
        EXPECT_EQ(g.boxOfPatch[static_cast<size_t>(id)], b);
        // Inside the box, to rounding of the cube's corner (1e-12 of its size).
        const Vec3 offset = p.centre.row(id).transpose() - g.centre(b);
        EXPECT_LE(offset.cwiseAbs().maxCoeff(), g.halfWidth * (1 + 1e-12));
      }
    }
  }
}

TEST(BoxGrid, NeighbourhoodsAreTheAdjacentNonEmptyBoxes) {
  const Patches p = randomPatches(5000, 22);
  const BoxGrid g = makeBoxGrid(p.centre, 6);  // ~23 patches per box: all 216 boxes non-empty
  ASSERT_EQ(g.boxes(), 216);
  for (int b = 0; b < g.boxes(); ++b) {
    const auto& c = g.cell[static_cast<size_t>(b)];
    int expected = 1;
    for (int d = 0; d < 3; ++d) expected *= (c[d] > 0) + 1 + (c[d] < 5);
    EXPECT_EQ(static_cast<int>(g.near[static_cast<size_t>(b)].size()), expected);
    for (int nb : g.near[static_cast<size_t>(b)]) {
      for (int d = 0; d < 3; ++d) EXPECT_LE(std::abs(g.cell[nb][d] - c[d]), 1);
    }
  }
  EXPECT_DOUBLE_EQ(g.outerRadius(), std::sqrt(3.0) * g.halfWidth);
}

TEST(BoxGrid, OneBoxHoldsEverything) {
  const Patches p = randomPatches(50, 23);
  const BoxGrid g = makeBoxGrid(p.centre, 1);
  ASSERT_EQ(g.boxes(), 1);
  EXPECT_EQ(g.near[0], std::vector<int>{0});
  EXPECT_THROW(makeBoxGrid(p.centre, 0), std::exception);
}

}  // namespace
}  // namespace radfmm
