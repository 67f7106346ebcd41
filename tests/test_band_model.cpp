// The carried band (methods/band_model.hpp, mlfmm's default under the
// point far rule): the far field carries the moment rule, and so do the
// P2P leaf pairs near some source's band edge; the P2P leaf pairs beyond
// every edge take Eq. (2). The ladder: the split of the P2P lists against
// brute force; the carried operator against the moment rule's (the same
// tree and far field) differs by exactly those point pairs; the carried
// operator against direct with the rule, within its far field's error and
// the rule's tail beyond the edges.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "core/error.hpp"
#include "kernel/form_factor.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/band_model.hpp"
#include "methods/direct.hpp"
#include "methods/make_operator.hpp"
#include "methods/near_field_correction.hpp"
#include "scene_fields.hpp"
#include "scene_tree.hpp"
#include "small_tree_options.hpp"

namespace radfmm {
namespace {

using testing::applyOnce;
using testing::testField;

// Per receiver i of `rows` and channel: sum over sources j at least their
// band edge away (NearRadii::bandAt(size_j) size_j, kernel frame) of
// |F_moment - F_point| x_j, the most by which the rule's tail can differ
// between the two rules at i.
RgbField tailBound(const Patches& p, const std::vector<Index>& rows, const RgbField& x,
                   const NearRadii& radii) {
  const KernelFrame frame = kernelFrame(p);
  const Eigen::VectorXd size = triangleSizes(p) / frame.scale;
  RgbField t = RgbField::Zero(static_cast<Index>(rows.size()), 3);
  for (size_t k = 0; k < rows.size(); ++k) {
    const Index i = rows[k];
    const Vec3 ci = frame.fromWorld(p.centre.row(i).transpose());
    const double xi[3] = {ci[0], ci[1], ci[2]}, ni[3] = {p.normal(i, 0), p.normal(i, 1), p.normal(i, 2)};
    for (Index j = 0; j < p.size(); ++j) {
      const Vec3 cj = frame.fromWorld(p.centre.row(j).transpose());
      const double reach = radii.bandAt(size(j)) * size(j);
      if (j == i || (cj - ci).squaredNorm() < reach * reach) continue;
      double v[9];
      for (int c = 0; c < 3; ++c) {
        const Vec3 q = frame.fromWorld(Vec3(p.vertices(j, 3 * c), p.vertices(j, 3 * c + 1), p.vertices(j, 3 * c + 2)));
        for (int d = 0; d < 3; ++d) v[3 * c + d] = q[d];
      }
      const double c3[3] = {cj[0], cj[1], cj[2]}, nj[3] = {p.normal(j, 0), p.normal(j, 1), p.normal(j, 2)};
      const double area = frame.areaFromWorld(p.area(j));
      const double diff = std::abs(momentFormFactor(xi, ni, v, nj, area) - pointFormFactor(xi, ni, c3, nj, area));
      t.row(static_cast<Index>(k)) += diff * x.row(j).cwiseAbs();
    }
  }
  return t;
}

TEST(BandModel, SplitKeepsOnlyPairsBeyondTheirEdgeInThePointList) {
  // The P2P lists of scene B's tree (N = 20,000, leaves of 64) split at the
  // default rule's band edges: every patch pair of a point entry is at
  // least its source's edge apart (brute force over every entry's pairs),
  // and the two lists together are the original, entry by entry in order.
  const testing::SceneTree s = testing::sceneTree("b.json", 20000, 64);
  const BoxTree& t = s.split.tree;
  const Patches& p = testing::cachedScene("b.json", 20000).patches;
  const DualTreeLists lists = dualTreeLists(s.split, s.boxes, kDefaultTheta, 125);
  const NearRadii radii = nearRadii(FormFactorOptions{});
  const Eigen::VectorXd size = triangleSizes(p) / kernelFrame(p).scale;
  std::vector<double> reach(t.order.size());
  for (size_t r = 0; r < reach.size(); ++r) reach[r] = radii.bandAt(size(t.order[r])) * size(t.order[r]);
  const SplitDirectList split = splitAtBandEdge(lists.direct, t, reach);
  ASSERT_GT(split.point.entries(), 0) << "some leaf pairs beyond every edge at this N";
  ASSERT_GT(split.moment.entries(), 0);
  EXPECT_EQ(split.point.entries() + split.moment.entries(), lists.direct.entries());
  Index pointPairs = 0;
  for (int target = 0; target < t.nodes(); ++target) {
    // The original list, in order, is the two merged in order
    const auto all = lists.direct.of(target), m = split.moment.of(target), q = split.point.of(target);
    ASSERT_EQ(all.size(), m.size() + q.size());
    size_t a = 0, b = 0;
    for (int source : all) {
      if (a < m.size() && m[a] == source) {
        ++a;
      } else {
        ASSERT_TRUE(b < q.size() && q[b] == source) << "target " << target << " source " << source;
        ++b;
      }
    }
    for (int source : q) {
      for (Index i = t.patchBegin[static_cast<size_t>(target)]; i < t.patchEnd[static_cast<size_t>(target)]; ++i) {
        for (Index j = t.patchBegin[static_cast<size_t>(source)]; j < t.patchEnd[static_cast<size_t>(source)]; ++j) {
          const double r = (s.centres.row(t.order[static_cast<size_t>(i)]) - s.centres.row(t.order[static_cast<size_t>(j)])).norm();
          ASSERT_GE(r, reach[static_cast<size_t>(j)]) << "rows " << i << ", " << j;
          ++pointPairs;
        }
      }
    }
  }
  std::cout << split.point.entries() << " of " << lists.direct.entries() << " entries, " << pointPairs
            << " pairs beyond every edge\n";
}

TEST(BandModel, CarriedDiffersFromTheMomentRuleByThePointPairsAlone) {
  // mlfmm carrying the band (the default rule) against mlfmm under
  // --far-rule moment, both as makeOperator makes them, in double: the
  // same tree, lists, far field (source moments) and near field (C, the
  // band to the moment radius), so they differ only in the P2P pairs beyond
  // every edge, Eq. (2) against the moment rule. At sampled receivers of
  // scene B (N = 5,000, leaves of 16, most facing pairs through the far
  // field) the difference is at most the tail bound (the moment term summed
  // over every source beyond its edge) plus 1e-12 of the row for rounding;
  // it is not zero (the point pairs are used). Measured: largest difference
  // 1.5e-6, largest bound 2.0e-4. P2M without the moments in the carried
  // operator alone makes it 4.0e-4 and fails. Point pairs inside the edges
  // fail here when many (a split at a tenth of the edges); a split at half
  // the edges stays within this loose bound (1.1e-4), and only the split
  // test above catches it.
  const Patches& p = testing::cachedScene("b.json", 5000).patches;
  const RgbField x = testField(p.size());
  MethodOptions o;
  o.method = "mlfmm";
  o.precision = Precision::Double;
  o.mlfmm = testing::smallTree(16);  // most facing pairs through the far field
  auto carried = makeOperator(o, p);
  const RgbField yc = applyOnce(*carried, x);
  const auto params = carried->parameters();
  ASSERT_GT(params["pair_shares"]["facing_far_field"].get<double>(), 0.5);
  ASSERT_TRUE(params["band_carried"].get<bool>());
  EXPECT_EQ(params["band_model"], "carry");
  ASSERT_GT(params["lists"]["direct_p2p_entries_point"].get<Index>(), 0);
  o.formFactor.farRule = FarRule::Moment;
  const RgbField ym = applyOnce(*makeOperator(o, p), x);
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 17) rows.push_back(i);
  const RgbField bound = tailBound(p, rows, x, nearRadii(FormFactorOptions{}));
  double largest = 0.0, worstExcess = -1.0;
  for (size_t k = 0; k < rows.size(); ++k) {
    const Index i = rows[k];
    const double scale = ym.row(i).cwiseAbs().maxCoeff();
    for (int c = 0; c < 3; ++c) {
      const double d = std::abs(yc(i, c) - ym(i, c));
      largest = std::max(largest, d);
      worstExcess = std::max(worstExcess, d - bound(static_cast<Index>(k), c) - 1e-12 * scale);
    }
  }
  std::cout << "largest difference " << largest << ", largest tail bound " << bound.maxCoeff() << "\n";
  EXPECT_LE(worstExcess, 0.0);
  EXPECT_GT(largest, 1e-9) << "the point pairs change the rows";
}

TEST(BandModel, CarriedMatchesTheRuleToItsFarFieldAndTail) {
  // The same carried operator against directGatherRows with the default
  // rule (the sampled errors' reference), scene B at N = 5,000, float as
  // the CLI runs it: per receiver within tau + the tail bound, tau the far
  // field's error measured here as mlfmm's under --far-rule moment against
  // direct with the moment rule (max abs over the rows, times 1.5 for
  // float's different roundings of the two operators). Leaves of 16, most
  // facing pairs through the far field. Measured: tau 1.6e-5 (with the
  // 1.5), largest error 1.6e-4, largest tail bound 2.0e-4; without P2M's
  // moments the error is 4.4e-4 and it fails.
  const Patches& p = testing::cachedScene("b.json", 5000).patches;
  const RgbField x = testField(p.size());
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 23) rows.push_back(i);
  MethodOptions o;
  o.method = "mlfmm";
  o.mlfmm = testing::smallTree(16);
  auto carried = makeOperator(o, p);
  const RgbField yc = applyOnce(*carried, x);
  ASSERT_GT(carried->parameters()["pair_shares"]["facing_far_field"].get<double>(), 0.5);
  const RgbField rule = directGatherRows(p, rows, x, o.formFactor);
  o.formFactor.farRule = FarRule::Moment;
  const RgbField ym = applyOnce(*makeOperator(o, p), x);
  const RgbField moment = directGatherRows(p, rows, x, o.formFactor);
  double tau = 0.0;
  for (size_t k = 0; k < rows.size(); ++k) {
    tau = std::max(tau, (ym.row(rows[k]) - moment.row(static_cast<Index>(k))).cwiseAbs().maxCoeff());
  }
  tau *= 1.5;
  const RgbField bound = tailBound(p, rows, x, nearRadii(FormFactorOptions{}));
  double worst = 0.0, worstExcess = -1.0;
  for (size_t k = 0; k < rows.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const double e = std::abs(yc(rows[k], c) - rule(static_cast<Index>(k), c));
      worst = std::max(worst, e);
      worstExcess = std::max(worstExcess, e - tau - bound(static_cast<Index>(k), c));
    }
  }
  std::cout << "tau " << tau << ", largest error " << worst << ", largest tail bound " << bound.maxCoeff() << "\n";
  EXPECT_LE(worstExcess, 0.0);
  // The tail is what the carried band adds: larger than the far field's error here
  EXPECT_GT(worst, 2.0 * tau);
}

TEST(BandModel, SumIsTheBandPairByPair) {
  // --band sum keeps the band on top of Eq. (2): within the far field's
  // error of direct with the rule (measured max abs 9.5e-7 on scene B at
  // N = 5,000, float, the default tree and M2L, x in [0.2, 1]; asserted 1e-5, far
  // below the carried band's tail there).
  const Patches& p = testing::cachedScene("b.json", 5000).patches;
  const RgbField x = testField(p.size());
  MethodOptions o;
  o.method = "mlfmm";
  o.mlfmm.band = BandModel::Sum;
  auto op = makeOperator(o, p);
  const RgbField y = applyOnce(*op, x);
  EXPECT_FALSE(op->parameters()["band_carried"].get<bool>());
  EXPECT_EQ(op->parameters()["band_model"], "sum");
  std::vector<Index> rows;
  for (Index i = 0; i < p.size(); i += 23) rows.push_back(i);
  const RgbField rule = directGatherRows(p, rows, x, o.formFactor);
  double worst = 0.0;
  for (size_t k = 0; k < rows.size(); ++k) {
    worst = std::max(worst, (y.row(rows[k]) - rule.row(static_cast<Index>(k))).cwiseAbs().maxCoeff());
  }
  std::cout << "max abs " << worst << "\n";
  EXPECT_LT(worst, 1e-5);
}

TEST(BandModel, NamesParseAndBadOnesAreRefused) {
  EXPECT_EQ(parseBandModel("carry"), BandModel::Carry);
  EXPECT_EQ(parseBandModel("sum"), BandModel::Sum);
  EXPECT_STREQ(bandModelName(BandModel::Carry), "carry");
  EXPECT_STREQ(bandModelName(BandModel::Sum), "sum");
  EXPECT_THROW(parseBandModel("Carry"), InputError);
  EXPECT_THROW(parseBandModel(""), InputError);
}

}  // namespace
}  // namespace radfmm
