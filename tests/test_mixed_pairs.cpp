// The mixed pairs' error criterion (methods/mixed_pairs.hpp) inside mlfmm:
// what it drops stays within the bound it reports and within the budget; what
// it sends through the far field keeps mlfmm's error at the far field's own
// level plus the budget; the pair classes still add up to N^2; the scene's
// radiosity bounds hold at the solution of scenes A and B; the screen's
// bounds hold receiver by receiver against the exact check, the screen
// stops early only where both its bounds already miss (after the exact
// checks' cap is spent), and what the screen admits on them alone stays
// within the reported bound of a direct apply.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "boxes/admissibility.hpp"
#include "boxes/normal_split.hpp"
#include "methods/direct.hpp"
#include "methods/mixed_pairs.hpp"
#include "methods/mlfmm.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"
#include "mixed_budget_inputs.hpp"
#include "scene_fields.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::BudgetInputs;
using testing::budgetInputs;
using testing::testField;

const GeneratedScene& scene(const std::string& file, Index n) { return testing::cachedScene(file, n); }

double maxAbs(const RgbField& a, const RgbField& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST(MixedPairs, DroppedPairsStayWithinTheReportedBoundAndTheBudget) {
  // theta 1e-3: no pair is separated, so no far field at all and the only
  // admission is "zero": y with the budget differs from y without it
  // (every mixed pair by P2P, exact) by exactly the dropped pairs, which
  // the reported bound sums pair by pair. In double the two differ
  // otherwise only by summation order (1e-15 of |y|). With x <= 1 and the
  // bound w = 1, the reported bound is within the budget.
  // Also with source moments (--far-rule moment): the wiring (mlfmm hands
  // the budget its moments, direct the same rule). The moment terms are
  // about 1e-4 of the kernel here, far inside the bound's slack, so the
  // budget's own sums of them are checked by
  // ExactCheckWithMomentsIsTheMomentRulesError and the screen's by
  // ScreenBoundsHoldReceiverByReceiver.
  const double tolerance = 1e-3;
  for (const bool moments : {false, true})
  for (const char* file : {"b.json", "a.json"}) {
    SCOPED_TRACE(std::string(file) + (moments ? " with moments" : ""));
    const Patches& p = scene(file, 3000).patches;
    const RgbField x = testField(p.size());
    MlfmmOptions o;
    o.leafSize = 16;
    o.theta = 1e-3;
    o.mixedTolerance = 0.0;
    o.sourceMoments = moments;
    auto exact = makeMlfmm(p, o, Precision::Double);
    const RgbField y0 = applyOnce(*exact, x);
    EXPECT_EQ(exact->parameters()["patch_pairs"]["mixed_dropped"].get<Index>(), 0) << "0: no admission";
    o.mixedTolerance = tolerance;
    o.radiosityBound = 1.0;
    auto op = makeMlfmm(p, o, Precision::Double);
    const RgbField y = applyOnce(*op, x);
    const auto params = op->parameters();
    EXPECT_GT(params["patch_pairs"]["mixed_dropped"].get<Index>(), 0) << "the criterion is exercised";
    EXPECT_EQ(params["patch_pairs"]["mixed_far_field"].get<Index>(), 0) << "nothing is separated";
    const double bound = params["mixed_criterion"]["last_apply_error_bound"].get<double>();
    const double rounding = 1e-14 * y0.cwiseAbs().maxCoeff();
    EXPECT_LE(maxAbs(y, y0), bound + rounding);
    EXPECT_LE(bound, tolerance * (1 + 1e-12));
    EXPECT_LE(params["mixed_criterion"]["largest_budget_spent"].get<double>(), tolerance * (1 + 1e-12));
  }
}

TEST(MixedPairs, SmoothPairsAddNoMoreThanTheBudgetToTheFarFieldsError) {
  // Scene A, N = 3000, every facing separated pair through the far field
  // (tensorCost near 0, as test_mlfmm.cpp), order 5, double. The budget
  // admits terminator pairs between spheres as smooth far pairs: against the
  // direct sum their error is the clamped part (at most the reported bound)
  // plus their interpolation error, the far field's own. Measured (this
  // commit) without the budget: max |y - direct| = 9.0e-6 of the largest
  // |y| (test_mlfmm.cpp bounds it by 2e-5); the assertion allows that
  // 2e-5 again for the pairs the budget adds to the far field. Measured
  // with the budget: max abs 8.5e-4 against a reported bound of 1.0e-3.
  // The same with source moments (--far-rule moment) against direct with
  // the moment rule (test_far_rule.cpp bounds that far field by 2e-5 too).
  const double tolerance = 1e-3;
  const Patches& p = scene("a.json", 3000).patches;
  const RgbField x = testField(p.size());
  for (const bool moments : {false, true}) {
    SCOPED_TRACE(moments ? "with moments" : "point sources");
    const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double, {}, moments), x);
    MlfmmOptions o;
    o.leafSize = 16;
    o.theta = testing::kMeasuredTheta;  // the theta of the 2e-5 far-field bound
    o.tensorCost = 1e-9;
    o.mixedTolerance = tolerance;
    o.radiosityBound = 1.0;
    o.sourceMoments = moments;
    auto op = makeMlfmm(p, o, Precision::Double);
    const RgbField y = applyOnce(*op, x);
    const auto params = op->parameters();
    EXPECT_GT(params["patch_pairs"]["mixed_far_field"].get<Index>(), 0) << "smooth admission is exercised";
    const double bound = params["mixed_criterion"]["last_apply_error_bound"].get<double>();
    EXPECT_LE(bound, tolerance * (1 + 1e-12));
    const double farField = 2 * 2e-5 * direct.cwiseAbs().maxCoeff();
    RecordProperty(moments ? "max_abs_moments" : "max_abs", std::to_string(maxAbs(y, direct)));
    RecordProperty(moments ? "bound_moments" : "bound", std::to_string(bound));
    EXPECT_LE(maxAbs(y, direct), bound + farField);
  }
}

TEST(MixedPairs, ScreenBoundsHoldReceiverByReceiver) {
  // The screen (mixed_pairs.hpp) against the exact check on every mixed
  // node pair small enough to be screened (64 leaves' worth), scenes A and
  // B at N = 3000, leaf size 16, with no budget spent: per receiver, each
  // model's upper bound is at least its exact weighted error (no
  // tolerance: the bound carries a 1e-9 margin for the normals' rounding,
  // far above double's 1e-16 in the exact sums, and the claim is an
  // inequality), and a model the screen rejects has a receiver whose exact
  // error exceeds the tolerance. Each outcome must occur on the two scenes
  // (B's few mixed pairs are all admitted).
  // With source moments (--far-rule moment) both the exact errors and the
  // bounds carry the moment terms.
  const double tolerance = 1e-3;
  for (const bool moments : {false, true}) {
  SCOPED_TRACE(moments ? "with moments" : "point sources");
  int zeroRejected = 0, smoothRejected = 0, zeroFits = 0;
  for (const char* file : {"a.json", "b.json"}) {
    SCOPED_TRACE(file);
    const BudgetInputs inputs = budgetInputs(scene(file, 3000).patches, moments);
    const BoxTree& t = inputs.split.tree;
    const NodeBoxes& boxes = inputs.boxes;
    const MixedPairBudget budget = inputs.budget(tolerance, INFINITY);
    int mixed = 0;
    std::vector<double> screenRows, checkRows;
    for (int target = 0; target < t.nodes(); ++target) {
      for (int source = 0; source < t.nodes(); ++source) {
        if (!budget.checkable(target, source) || classifyPair(boxes, target, source) != PairClass::Mixed) continue;
        ++mixed;
        screenRows.resize(budget.errorRows(target));
        checkRows.resize(budget.errorRows(target));
        const auto screen = budget.screen(target, source, true, screenRows.data());
        const auto exact = budget.check(target, source, checkRows.data());
        double zeroMax = 0, smoothMax = 0, zeroBoundMax = 0;
        for (Index k = 0; k < exact.rows; ++k) {
          ASSERT_GE(screen.bound.zero[k], exact.zero[k]) << target << " <- " << source << " receiver " << k;
          ASSERT_GE(screen.bound.smooth[k], exact.smooth[k]) << target << " <- " << source << " receiver " << k;
          zeroMax = std::max(zeroMax, exact.zero[k]);
          smoothMax = std::max(smoothMax, exact.smooth[k]);
          zeroBoundMax = std::max(zeroBoundMax, screen.bound.zero[k]);
        }
        EXPECT_GE(screen.bound.zeroUnit, exact.zeroUnit);
        EXPECT_GE(screen.bound.smoothUnit, exact.smoothUnit);
        if (screen.zeroRejected) {
          ++zeroRejected;
          EXPECT_GT(zeroMax, tolerance) << target << " <- " << source;
        }
        if (screen.smoothRejected) {
          ++smoothRejected;
          EXPECT_GT(smoothMax, tolerance) << target << " <- " << source;
        }
        if (zeroBoundMax <= tolerance) ++zeroFits;
      }
    }
    RecordProperty(std::string("mixed_pairs_") + file + (moments ? "_moments" : ""), mixed);
  }
  RecordProperty(moments ? "zero_admitted_on_bound_moments" : "zero_admitted_on_bound", zeroFits);
  EXPECT_GT(zeroRejected, 0);
  EXPECT_GT(smoothRejected, 0);
  EXPECT_GT(zeroFits, 0);
  }
}

TEST(MixedPairs, ExactCheckWithMomentsIsTheMomentRulesError) {
  // The exact check with source moments against the two models' errors
  // written out pair by pair with Eigen (mixed_pairs.hpp): dZ = |F| with the
  // moment term where both cosines are positive, dS = |a b / r^4 + 1/2 H : M|
  // where a clamp holds, times w_j A_j / pi. Scene A at N = 3000, every
  // mixed node pair the check may take (the first 200): the same sums to
  // 1e-12 of the largest (summation order, and M n_j = 0 to rounding, which
  // the code's closed form assumes and this general Hessian does not).
  // Without the moment terms the check differs by a measured 1.1e-4 of the
  // largest (zero model), so this can fail.
  const BudgetInputs inputs = budgetInputs(scene("a.json", 3000).patches, /*moments=*/true);
  const BoxTree& t = inputs.split.tree;
  const RowPatches& rows = inputs.in.rows;
  const MixedPairBudget budget = inputs.budget(1e-3, INFINITY);
  double largest = 0.0, worst = 0.0, momentShare = 0.0;
  int pairs = 0;
  std::vector<double> storage;
  for (int target = 0; target < t.nodes() && pairs < 200; ++target) {
    for (int source = 0; source < t.nodes() && pairs < 200; ++source) {
      if (!budget.checkable(target, source) || classifyPair(inputs.boxes, target, source) != PairClass::Mixed) continue;
      ++pairs;
      storage.resize(budget.errorRows(target));
      const auto exact = budget.check(target, source, storage.data());
      for (Index i = t.patchBegin[static_cast<size_t>(target)]; i < t.patchEnd[static_cast<size_t>(target)]; ++i) {
        const auto u = static_cast<size_t>(i);
        const Eigen::Vector3d ci(rows.x[u], rows.y[u], rows.z[u]), ni(rows.nx[u], rows.ny[u], rows.nz[u]);
        double zero = 0.0, smooth = 0.0, withoutMoments = 0.0;
        for (Index j = t.patchBegin[static_cast<size_t>(source)]; j < t.patchEnd[static_cast<size_t>(source)]; ++j) {
          const auto k = static_cast<size_t>(j);
          const Eigen::Vector3d d = Eigen::Vector3d(rows.x[k], rows.y[k], rows.z[k]) - ci;
          const Eigen::Vector3d nj(rows.nx[k], rows.ny[k], rows.nz[k]);
          Eigen::Matrix3d m;
          m << rows.moment[0][k], rows.moment[1][k], rows.moment[2][k], rows.moment[1][k], rows.moment[3][k],
              rows.moment[4][k], rows.moment[2][k], rows.moment[4][k], rows.moment[5][k];
          const double r2 = d.squaredNorm(), a = ni.dot(d), b = -nj.dot(d);
          if (!(r2 > 0.0)) continue;
          // 1/2 H : M from the kernel a b s's Hessian in the source point,
          // s = r^-4, grad a = n_i, grad b = -n_j (not the code's closed form)
          const double sr = 1.0 / (r2 * r2);
          const Eigen::Vector3d ga = ni, gb = -nj, gs = -4.0 * sr / r2 * d;
          const Eigen::Matrix3d hs = -4.0 * sr / r2 * Eigen::Matrix3d::Identity() + 24.0 * sr / (r2 * r2) * d * d.transpose();
          const Eigen::Matrix3d h = sr * (ga * gb.transpose() + gb * ga.transpose()) +
                                    a * (gb * gs.transpose() + gs * gb.transpose()) +
                                    b * (ga * gs.transpose() + gs * ga.transpose()) + a * b * hs;
          const double g = 0.5 * h.cwiseProduct(m).sum();
          const double value = std::abs(a * b / (r2 * r2) + g) * rows.areaOverPi[k] * inputs.in.weights[k];
          (a > 0.0 && b > 0.0 ? zero : smooth) += value;
          if (a > 0.0 && b > 0.0) withoutMoments += std::abs(a * b / (r2 * r2)) * rows.areaOverPi[k] * inputs.in.weights[k];
        }
        const Index row = i - t.patchBegin[static_cast<size_t>(target)];
        largest = std::max({largest, zero, smooth});
        worst = std::max({worst, std::abs(exact.zero[row] - zero), std::abs(exact.smooth[row] - smooth)});
        momentShare = std::max(momentShare, std::abs(zero - withoutMoments));
      }
    }
  }
  ASSERT_GT(pairs, 0);
  RecordProperty("moment_terms_of_largest", std::to_string(momentShare / largest));
  EXPECT_LT(worst, 1e-12 * largest);
  EXPECT_GT(momentShare, 1e-6 * largest) << "the moment terms are there to be missed";
}

TEST(MixedPairs, ScreenStopsEarlyOnlyWhenBothBoundsMissAndTheCapIsSpent) {
  // The screen after the cap is spent (cap 0) against the full screen
  // (unlimited cap) on every mixed pair of scene A at N = 3000, leaf size
  // 16, nothing spent, with and without the smooth model: a screen that
  // stops (decidedRefine) must have, in the full screen's rows, a receiver
  // whose zero bound exceeds the tolerance and, where smooth is allowed, one
  // whose smooth bound does; every other screen's rows and units are the
  // full screen's, bit for bit (the same arithmetic); and every screen
  // whose bounds both miss stops. The tolerance, 1e-5,
  // makes each outcome occur, including "zero misses, smooth fits", where
  // stopping would refuse a pair the bounds admit as smooth.
  const double tolerance = 1e-5;
  const BudgetInputs inputs = budgetInputs(scene("a.json", 3000).patches);
  const BoxTree& t = inputs.split.tree;
  const NodeBoxes& boxes = inputs.boxes;
  const MixedPairBudget full = inputs.budget(tolerance, INFINITY);
  const MixedPairBudget capped = inputs.budget(tolerance, 0.0);
  int stopped = 0, zeroMissSmoothFits = 0, completed = 0;
  std::vector<double> fullRows, cappedRows;
  for (int target = 0; target < t.nodes(); ++target) {
    for (int source = 0; source < t.nodes(); ++source) {
      if (!full.checkable(target, source) || classifyPair(boxes, target, source) != PairClass::Mixed) continue;
      for (const bool smoothAllowed : {false, true}) {
        fullRows.assign(full.errorRows(target), -1.0);
        cappedRows.assign(capped.errorRows(target), -1.0);
        const auto a = full.screen(target, source, smoothAllowed, fullRows.data());
        const auto b = capped.screen(target, source, smoothAllowed, cappedRows.data());
        EXPECT_FALSE(a.decidedRefine) << "the full screen never stops";
        double zeroMax = 0, smoothMax = 0;
        for (Index k = 0; k < a.bound.rows; ++k) {
          zeroMax = std::max(zeroMax, a.bound.zero[k]);
          smoothMax = std::max(smoothMax, a.bound.smooth[k]);
        }
        if (smoothAllowed && zeroMax > tolerance && smoothMax <= tolerance) ++zeroMissSmoothFits;
        // and conversely: where both miss, the capped screen stops, however
        // far into the rows the first misses are (the blocks decide how
        // soon, not whether)
        const bool bothMiss = zeroMax > tolerance && (!smoothAllowed || smoothMax > tolerance);
        EXPECT_EQ(b.decidedRefine, bothMiss) << target << " <- " << source;
        if (b.decidedRefine) {
          ++stopped;
          EXPECT_GT(zeroMax, tolerance) << target << " <- " << source;
          if (smoothAllowed) {
            EXPECT_GT(smoothMax, tolerance) << target << " <- " << source;
          }
          continue;
        }
        ++completed;
        ASSERT_EQ(fullRows, cappedRows) << target << " <- " << source;
        EXPECT_EQ(a.bound.zeroUnit, b.bound.zeroUnit);
        EXPECT_EQ(a.bound.smoothUnit, b.bound.smoothUnit);
      }
    }
  }
  RecordProperty("stopped", stopped);
  RecordProperty("completed", completed);
  RecordProperty("zero_misses_smooth_fits", zeroMissSmoothFits);
  EXPECT_GT(stopped, 0);
  EXPECT_GT(completed, 0);
  EXPECT_GT(zeroMissSmoothFits, 0);
}

TEST(MixedPairs, ScreenedAdmissionsStayWithinTheReportedBoundOfADirectApply) {
  // theta 1e-3 (nothing separated: no far field, only "zero" admissions):
  // mlfmm in double then differs from the direct sum by the admitted
  // mixed pairs, within the reported bound, and otherwise by the zero
  // class's cosines below 1e-12 of |d| and summation order, 1e-12 of the
  // largest |y| (as test_mlfmm.cpp's root-leaf test). With the exact
  // checks' cap at 0 every admission rests on the screen's bounds alone; with
  // an unlimited cap the exact checks decide what the screen leaves. Both
  // orders of admission (methods/mixed_order.hpp): the guarantee must not
  // depend on which pairs get the budget first.
  // And with source moments against direct with the moment rule.
  const double tolerance = 1e-3;
  for (const bool moments : {false, true})
  for (const char* file : {"b.json", "a.json"}) {
    const Patches& p = scene(file, 3000).patches;
    const RgbField x = testField(p.size());
    const RgbField direct = applyOnce(*makeDirectOperator(p, Precision::Double, {}, moments), x);
    const double unlimited = std::numeric_limits<double>::infinity();
    const std::pair<double, MixedOrder> runs[] = {{0.0, MixedOrder::BreadthFirst},
                                                  {0.0, MixedOrder::SavedWorkPerError},
                                                  {unlimited, MixedOrder::BreadthFirst},
                                                  {unlimited, MixedOrder::SavedWorkPerError}};
    for (const auto& [cap, order] : runs) {
      SCOPED_TRACE(std::string(file) + " cap " + std::to_string(cap) +
                   (order == MixedOrder::BreadthFirst ? " breadth first" : " saved work per error") +
                   (moments ? " with moments" : ""));
      MlfmmOptions o;
      o.sourceMoments = moments;
      o.mixedOrder = order;
      o.leafSize = 16;
      o.theta = 1e-3;
      o.mixedTolerance = tolerance;
      o.radiosityBound = 1.0;  // x <= 1
      o.mixedCheckLeavesPerPatch = cap;
      auto op = makeMlfmm(p, o, Precision::Double);
      const RgbField y = applyOnce(*op, x);
      const auto params = op->parameters();
      const auto& mixed = params["mixed_criterion"];
      EXPECT_GT(params["patch_pairs"]["mixed_dropped"].get<Index>(), 0) << "the criterion is exercised";
      EXPECT_GT(mixed["admitted_on_bound_node_pairs"].get<Index>(), 0) << "the screen admits";
      if (cap == 0.0) {
        EXPECT_EQ(mixed["checked_pairs"].get<Index>(), 0);
      } else {
        EXPECT_GT(mixed["checked_pairs"].get<Index>(), 0);
        EXPECT_EQ(mixed["capped_node_pairs"].get<Index>(), 0);
      }
      const double bound = mixed["last_apply_error_bound"].get<double>();
      RecordProperty("max_abs", std::to_string(maxAbs(y, direct)));
      RecordProperty("bound", std::to_string(bound));
      EXPECT_LE(maxAbs(y, direct), bound + 1e-12 * direct.cwiseAbs().maxCoeff());
      EXPECT_LE(bound, tolerance * (1 + 1e-12));
    }
  }
}

TEST(MixedPairs, ClassesStillAddUpToAllPairs) {
  for (const char* file : {"a.json", "b.json"}) {
    const Patches& p = scene(file, 3000).patches;
    MlfmmOptions o;
    o.leafSize = 16;
    o.tensorCost = 1e-9;
    o.mixedTolerance = 1e-3;
    const auto pairs = makeMlfmm(p, o, Precision::Float)->parameters()["patch_pairs"];
    const Index total = pairs["zero"].get<Index>() + pairs["facing_far_field"].get<Index>() +
                        pairs["mixed_dropped"].get<Index>() + pairs["mixed_far_field"].get<Index>() +
                        pairs["direct"].get<Index>();
    EXPECT_EQ(total, p.size() * p.size()) << file << ": every patch pair, i = j included, in one class";
  }
}

TEST(MixedPairs, SceneRadiosityBoundsHoldAtTheSolution) {
  // The budget assumes R_j <= w_j = max_c (E_j + rho_j H), H from the
  // power balance (mixed_pairs.hpp). Checked on A and B at N = 2000
  // against the direct method's solution after 60 Jacobi steps (converged
  // to about 1e-7 at their spectral radii, 0.3 to 0.8): every patch, every
  // channel. A margin of 0 (the claim is an inequality); the smallest
  // ratio w / R is recorded (1 at the lights, where w = E = R).
  for (const char* file : {"a.json", "b.json"}) {
    const Patches& p = scene(file, 2000).patches;
    auto op = makeDirectOperator(p, Precision::Double);
    JacobiOptions jacobi;
    jacobi.iterations = 60;
    const RgbField r = solveJacobi(*op, p, jacobi).radiosity;
    const std::vector<double> w = radiosityBounds(p);
    double smallest = INFINITY;
    for (Index i = 0; i < p.size(); ++i) {
      const double rmax = r.row(i).maxCoeff();
      EXPECT_LE(rmax, w[static_cast<size_t>(i)]) << file << " patch " << i;
      if (rmax > 0) smallest = std::min(smallest, w[static_cast<size_t>(i)] / rmax);
    }
    RecordProperty(std::string("smallest_w_over_R_") + file, std::to_string(smallest));
  }
}

}  // namespace
}  // namespace radfmm
