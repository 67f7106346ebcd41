// mlfmm's per-offset M2L made fast (issue 11, part 5; `--m2l per-offset`):
// the randomised range finder of methods/m2l_low_rank.hpp meets its bound
// on real M2L keys, and the per-offset apply spread over tasks
// (methods/m2l_per_offset.hpp) is bit-identical for 1 and 2 threads and
// gives the on-the-fly M2L's sums on the same tree.

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/SVD>

#include <string>
#include <vector>

#include "methods/chebyshev.hpp"
#include "methods/m2l_kernel.hpp"
#include "methods/m2l_low_rank.hpp"
#include "methods/make_operator.hpp"
#include "methods/mlfmm.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::testField;

// The largest singular value (the spectral norm) of a.
double spectral(const Eigen::MatrixXd& a) { return Eigen::BDCSVD<Eigen::MatrixXd>(a).singularValues()[0]; }

TEST(M2lLowRank, MeetsItsBoundOnM2lKeys) {
  // Order 5 (P = 125, K 375 x 375), keys of the shared cube's far field:
  // the nearest admissible offsets at theta 0.5 (4, 0, 0) and (3, 3, 2), a
  // far one, and a source twice the target's size. The bound of
  // m2l_low_rank.hpp, |K - L R|_2 <= 1.5 tol s_0, is a guarantee of the
  // residual check, not a measurement: asserted as it stands. At 1e-12 the
  // ranks (> 100) outgrow the first 64 samples, so the growth is exercised.
  // The rank must not exceed the full SVD's truncated rank by more than a
  // few (the sketch's s_i approximate K's from below): +2 allowed.
  const ChebyshevBasis basis(5);
  const UnitAxes<double> axes(basis);
  const UnitGrid<double> grid = axes.view();
  struct Key {
    Vec3 offset;
    double ratio;
  };
  bool grew = false, sketched = false;
  for (const Key& key : {Key{{4, 0, 0}, 1.0}, Key{{3, 3, 2}, 1.0}, Key{{9, -5, 7}, 1.0}, Key{{6, 2, 0}, 2.0}}) {
    const Eigen::MatrixXd k = m2lMatrix(grid, key.offset, key.ratio, 1.0);
    const Eigen::VectorXd s = Eigen::BDCSVD<Eigen::MatrixXd>(k).singularValues();
    for (const double tol : {1e-4, 1e-7, 1e-12}) {
      SCOPED_TRACE(::testing::Message() << key.offset.transpose() << " ratio " << key.ratio << " tol " << tol);
      const LowRank f = lowRank(k, tol, 7);
      ASSERT_EQ(f.left.cols(), f.right.rows());
      EXPECT_LE(spectral(k - f.left * f.right), 1.5 * tol * s[0]);
      Eigen::Index exact = 0;
      while (exact < s.size() && s[exact] > tol * s[0]) ++exact;
      EXPECT_LE(f.left.cols(), exact + 2);
      EXPECT_GE(f.left.cols(), exact - 2);
      sketched |= f.samples < k.rows();
      grew |= f.samples > 64 && f.samples < k.rows();
    }
  }
  EXPECT_TRUE(sketched) << "the randomised path is exercised";
  EXPECT_TRUE(grew) << "the sketch's growth is exercised";
}

// --m2l per-offset's options on a small tree with every facing separated
// pair through the far field, in tasks of `taskEntries` covered entries.
// The truncation these tests' bounds were measured at (the default until
// it became kDefaultM2lRankTolerance = 1e-5)
constexpr double kMeasuredRankTolerance = 1e-7;

MlfmmOptions perOffset(int taskEntries) {
  MlfmmOptions o;
  o.leafSize = 16;
  o.tensorCost = 1e-9;
  o.mixedTolerance = 0.0;
  setM2lMode(o, "per-offset", kMeasuredRankTolerance);
  o.m2lPerOffsetMinEntries = 1;  // every key: as many covered entries as there are
  o.m2lTaskEntries = taskEntries;
  return o;
}

TEST(M2lLowRank, GramTruncationMeetsTheBoundAtTheDefaultTolerance) {
  // At tol >= 1e-5 the sketch is truncated from the eigenpairs of B B^T and
  // its residual taken from |K|_F^2 - |B|_F^2 (m2l_low_rank.cpp). On tensor
  // keys (375 x 375) and planar ones (125 rows or columns, first sketch 24
  // as m2l_per_offset.cpp's), at 1e-5 (the default) and 1e-4: the bound
  // |K - L R|_2 <= 1.5 tol s_0 (a guarantee, the cut lowered by the Gram
  // matrix's rounding; asserted as it stands), the columns of L
  // orthonormal (Q U_r, both orthonormal: 1e-12 for rounding of a 375-row
  // product), and the rank within one of the SVD's count (the
  // sketch's s_i approximate K's from below, and a singular value within the
  // Gram matrix's rounding of the cut may fall either way).
  const ChebyshevBasis basis(5);
  const UnitAxes<double> axes(basis);
  const UnitGrid<double> grid = axes.view();
  const Vec3 up(0, 0, 1), down(0, 0, -1), side(1, 0, 0);
  struct Key {
    Vec3 offset;
    const Vec3* target;
    const Vec3* source;
    Eigen::Index first;  // the first sketch's samples, as m2l_per_offset.cpp gives them
  };
  for (const Key& key : {Key{{6, 2, 0}, nullptr, nullptr, 64}, Key{{5, 4, 3}, nullptr, nullptr, 64},
                         Key{{9, -5, 7}, nullptr, nullptr, 64}, Key{{2, 1, 6}, &up, &down, 24},
                         Key{{4, 2, 6}, &up, &down, 24}, Key{{6, 0, 3}, &side, &up, 24},
                         Key{{0, 8, 5}, &side, nullptr, 24}, Key{{4, 2, 8}, nullptr, &up, 24}}) {
    const Eigen::MatrixXd k = m2lMatrix(grid, key.offset, 1.0, 1.0, key.target, key.source);
    const Eigen::VectorXd s = Eigen::BDCSVD<Eigen::MatrixXd>(k).singularValues();
    for (const double tol : {1e-5, 1e-4}) {
      SCOPED_TRACE(::testing::Message()
                   << key.offset.transpose() << " planar " << (key.target != nullptr) << "/"
                   << (key.source != nullptr) << " tol " << tol);
      const LowRank f = lowRank(k, tol, 3, key.first);
      ASSERT_EQ(f.left.cols(), f.right.rows());
      EXPECT_LT(f.samples, std::min(k.rows(), k.cols())) << "the sketch, not the full SVD";
      EXPECT_LE(spectral(k - f.left * f.right), 1.5 * tol * s[0]);
      const Eigen::MatrixXd gram = f.left.transpose() * f.left;
      EXPECT_LE((gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff(),
                1e-12);
      Eigen::Index exact = 0;
      while (exact < s.size() && s[exact] > tol * s[0]) ++exact;
      EXPECT_LE(f.left.cols(), exact + 1);
      EXPECT_GE(f.left.cols(), exact - 1);
    }
  }
}

TEST(M2lLowRank, MeetsItsBoundWhereEigensDivideAndConquerSvdDoesNot) {
  // A planar key (methods/planar_nodes.hpp) found by a search over offsets
  // and axis normals at order 3: P x P = 27 x 27, whose BDCSVD (Eigen 3.4)
  // reconstructs it only to 2.5e-6 of |K|_F. lowRank must notice and take
  // Jacobi's SVD: |K - L R|_2 <= 1.5 tol s_0 (its bound), at a tolerance far
  // below that defect. Skipped where Eigen's SVD is right (nothing to catch).
  const ChebyshevBasis basis(3);
  const UnitAxes<double> axes(basis);
  const UnitGrid<double> grid = axes.view();
  const Vec3 nt(0, 1, 0), ns(0, 0, 1);
  const Eigen::MatrixXd k = m2lMatrix(grid, Vec3(4, 0, 6), 0.5, 1.0, &nt, &ns);
  const Eigen::BDCSVD<Eigen::MatrixXd> fast(k, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const double fastError =
      (k - fast.matrixU() * fast.singularValues().asDiagonal() * fast.matrixV().transpose()).norm() / k.norm();
  if (fastError <= 1e-11) GTEST_SKIP() << "this Eigen's BDCSVD reconstructs the key (" << fastError << ")";
  const double tol = 1e-9;
  const LowRank f = lowRank(k, tol, 1);
  EXPECT_TRUE(f.jacobi);
  EXPECT_LE(spectral(k - f.left * f.right), 1.5 * tol * spectral(k)) << "BDCSVD alone: " << fastError;
}

TEST(M2lPerOffsetThreads, OneAndTwoThreadsAgreeBitForBit) {
  // Each task owns its targets and its batches are fixed at setup: the
  // thread count changes the schedule, not one sum. Tasks of 16 entries so
  // that B at N = 3000 (about 2,000 M2L entries over the shared cube) has
  // over a hundred of them; tolerance 0: any difference fails.
  const Patches& p = testing::cachedScene("b.json", 3000).patches;
  const RgbField x = testField(p.size());
  auto op = makeMlfmm(p, perOffset(16), Precision::Float);
  const auto params = op->parameters();
  EXPECT_GT(params["m2l_per_offset"]["tasks"].get<Index>(), 50) << "many tasks";
  EXPECT_GT(params["m2l_per_offset"]["relabels"].get<Index>(), 0) << "relabelling is exercised";
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const RgbField one = applyOnce(*op, x);
  omp_set_num_threads(2);
  const RgbField two = applyOnce(*op, x), again = applyOnce(*op, x);
  omp_set_num_threads(saved);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((one - again).cwiseAbs().maxCoeff(), 0.0);
  // The operators factorised in parallel (seeded per key): built on one
  // thread, the same operator to the bit
  omp_set_num_threads(1);
  auto serial = makeMlfmm(p, perOffset(16), Precision::Float);
  omp_set_num_threads(2);
  const RgbField built = applyOnce(*serial, x);
  omp_set_num_threads(saved);
  EXPECT_EQ((built - two).cwiseAbs().maxCoeff(), 0.0) << "setup on 1 and 2 threads";
  EXPECT_EQ(serial->parameters()["m2l_per_offset"]["largest_range_residual"],
            params["m2l_per_offset"]["largest_range_residual"]);
}

TEST(M2lPerOffsetThreads, TasksGiveTheOnTheFlySumsOnTheSameTree) {
  // The same shared-cube tree with M2L on the fly, double: the per-offset
  // sums differ by the operators' truncation at 1e-7 (relative to each
  // key's s_0; measured 9.9e-9 of max |y| at order 3 with a full SVD,
  // test_m2l_offsets.cpp) and by the order of the sums (1e-12): bound 1e-7
  // of max |y|, the one of PerOffsetOperatorsGiveTheOnTheFlyResults, for
  // one task and for tasks of 16 entries (which must agree to 1e-12: the
  // same products, batched differently). Order 3 as there.
  for (const char* file : {"b.json", "a.json"}) {
    SCOPED_TRACE(file);
    const Patches& p = testing::cachedScene(file, 3000).patches;
    const RgbField x = testField(p.size());
    MlfmmOptions fly = perOffset(16);
    fly.order = 3;
    fly.m2lPerOffsetMinEntries = 0;
    const RgbField reference = applyOnce(*makeMlfmm(p, fly, Precision::Double), x);
    const double scale = reference.cwiseAbs().maxCoeff();
    MlfmmOptions many = perOffset(16), single = perOffset(1 << 30);
    many.order = single.order = 3;
    auto manyOp = makeMlfmm(p, many, Precision::Double);
    const RgbField yMany = applyOnce(*manyOp, x);
    const RgbField ySingle = applyOnce(*makeMlfmm(p, single, Precision::Double), x);
    EXPECT_GT(manyOp->parameters()["m2l_per_offset"]["covered_entries"].get<Index>(), 0);
    EXPECT_LT((yMany - reference).cwiseAbs().maxCoeff() / scale, 1e-7);
    EXPECT_LT((yMany - ySingle).cwiseAbs().maxCoeff() / scale, 1e-12);
  }
}

// A tree whose M2L keys the range finder sketches: order 5 (3P = 375), so
// that sketches of 64 and 128 samples are below half the full rank; at a
// tolerance of 1e-9 many keys need more than the first 64. (Written by a
// helper with a shared-basis form, branch sbasis, not merged: README.)
MlfmmOptions sketched(double tolerance) {
  MlfmmOptions o = perOffset(16);
  setM2lMode(o, "per-offset", tolerance);
  o.m2lPerOffsetMinEntries = 1;
  o.order = 5;
  // The tensor keys (3P = 375) whose sketches this is about: planar nodes'
  // operators (P = 125 rows or columns, a first sketch of 24) off
  o.planarNodes = false;
  return o;
}

TEST(M2lPerOffset, TasksGiveTheOnTheFlySumsWhereTheRangeFinderSketches) {
  // Per-offset against the same tree's on-the-fly M2L (double), at order 5
  // where the range finder sketches (the order-3 test above reaches the
  // full SVD on every key). Each entry's operator is off by at most
  // 1.5 tol s_0 of its key (m2l_low_rank.hpp); how that reaches y is not
  // bounded here (the multipoles take both signs, so the entries' errors
  // may add while their sums cancel), so the bound is empirical: 10 x
  // 1.5 tol of max |y|, against 3.3e-11 (B) and 4.1e-11 (A) measured at
  // 1e-9, and 5.7e-8 on B for the range finder without its residual check
  // (the fault it must catch).
  const double tol = 1e-9;
  for (const char* file : {"b.json", "a.json"}) {
    SCOPED_TRACE(file);
    const Patches& p = testing::cachedScene(file, 3000).patches;
    const RgbField x = testField(p.size());
    MlfmmOptions fly = sketched(tol);
    fly.m2lPerOffsetMinEntries = 0;
    const RgbField reference = applyOnce(*makeMlfmm(p, fly, Precision::Double), x);
    const double scale = reference.cwiseAbs().maxCoeff();
    auto op = makeMlfmm(p, sketched(tol), Precision::Double);
    const RgbField y = applyOnce(*op, x);
    const auto per = op->parameters()["m2l_per_offset"];
    EXPECT_GT(per["covered_entries"].get<Index>(), 0);
    EXPECT_LT(per["mean_samples"].get<double>(), 375.0) << "the range finder sketches";
    EXPECT_GT(per["mean_samples"].get<double>(), 64.0) << "some key needs more than the first sketch";
    const double err = (y - reference).cwiseAbs().maxCoeff() / scale;
    RecordProperty(std::string(file) + " per-offset", ::testing::PrintToString(err));
    EXPECT_LT(err, 10 * 1.5 * tol) << per.dump();
  }
}

}  // namespace
}  // namespace radfmm
