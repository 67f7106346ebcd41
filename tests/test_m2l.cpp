// The two-box hand-built case of issue 3 through the methods' own
// expansions (methods/expansions.hpp): a source box's S-expansion (P2M),
// translated to a far receiving box's R-checks (M2L), fitted to its
// R-proxies and evaluated at its patches (L2P), against the direct sum from
// the source patches to the receiving patches.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "methods/expansions.hpp"
#include "test_expansions_setup.hpp"

namespace radfmm {
namespace {

using namespace expansion_test;

double m2lError(double distance) {
  const double h = 1.0;
  // Two room corners (384 patches each, three normals: boxes of scene B),
  // the receiving one's +y and +z walls seeing the source obliquely. With
  // fewer distinct normals than P the fits converge with distance (for
  // curved boxes the error levels off at P = 80; tests/test_expansions.cpp).
  const BoxPatches source = roomCorner(Vec3::Zero(), h);
  const BoxPatches receiver = roomCorner(Vec3(distance * h, 0, 0), h);
  SurfaceOptions o;  // P = 80, M = 320 < 384 patches: both expansions are fitted
  const SExpansion s = makeSExpansion(source, o, kDefaultFitCutoff);
  const RExpansion r = makeRExpansion(receiver, o, kDefaultFitCutoff);
  EXPECT_FALSE(s.exact);
  EXPECT_FALSE(r.exact);
  const Eigen::VectorXd x = randomValues(source.patches.size(), 5);
  const Eigen::VectorXd proxyS = s.proxyFromSources * x;                          // P2M
  const Eigen::VectorXd checks = formFactorMatrix(r.check, s.proxy) * proxyS;     // M2L
  const Eigen::VectorXd proxyR = r.proxyFromCheck * checks;                      // R-fit
  const Eigen::VectorXd y = formFactorMatrix(receiver.patches, r.proxy) * proxyR;  // L2P
  const Eigen::VectorXd direct = formFactorMatrix(receiver.patches, source.patches) * x;
  return (y - direct).norm() / direct.norm();
}

TEST(M2L, TwoFarBoxesMatchTheDirectSum) {
  // Receiving box centred 4, 8 and 16 half-widths away along x (4 h is the
  // nearest far box). Measured relative L2 error 1.8e-4, 1.0e-5, 2.2e-5:
  // bounds 1.5x that (other compilers' rounding of the fits). Beyond 8 h
  // the error stops falling: the fit cutoff's floor (surfaces/fit.hpp).
  const double e4 = m2lError(4.0), e8 = m2lError(8.0), e16 = m2lError(16.0);
  RecordProperty("rel_l2", fmt::format("{:.3e} {:.3e} {:.3e}", e4, e8, e16));
  EXPECT_LT(e4, 2.7e-4);
  EXPECT_LT(e8, 1.5e-5);
  EXPECT_LT(e16, 3.3e-5);
  EXPECT_LT(e8, 0.2 * e4);
}

}  // namespace
}  // namespace radfmm
