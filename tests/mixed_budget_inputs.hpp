#pragma once
// Shared by the mixed-pair tests: a scene's tree at leaf size 16 with its
// node boxes and its patches in tree row order, what a MixedPairBudget
// reads (methods/mixed_pairs.hpp), as mlfmm hands them to it.

#include <numbers>
#include <vector>

#include "boxes/admissibility.hpp"
#include "boxes/normal_split.hpp"
#include "kernel/triangle_quadrature.hpp"
#include "methods/mixed_pairs.hpp"
#include "scene/patches.hpp"

namespace radfmm::testing {

// A scene's patches in tree row order, as mlfmm hands them to the budget
struct RowInputs {
  RowPatches rows;
  std::vector<double> weights;
};
// moments: the triangles' second moments too (world frame, as the rows)
inline RowInputs rowInputs(const Patches& p, const BoxTree& t, bool moments = false) {
  RowInputs in;
  const std::vector<double> byId = radiosityBounds(p);
  for (Index r = 0; r < p.size(); ++r) {
    const Index id = t.order[static_cast<size_t>(r)];
    in.rows.x.push_back(p.centre(id, 0));
    in.rows.y.push_back(p.centre(id, 1));
    in.rows.z.push_back(p.centre(id, 2));
    in.rows.nx.push_back(p.normal(id, 0));
    in.rows.ny.push_back(p.normal(id, 1));
    in.rows.nz.push_back(p.normal(id, 2));
    in.rows.areaOverPi.push_back(p.area(id) * std::numbers::inv_pi);
    in.weights.push_back(byId[static_cast<size_t>(id)]);
    if (moments) {
      double v[9], m[6], trace;
      for (int k = 0; k < 9; ++k) v[k] = p.vertices(id, k);
      secondMoment(v, m, trace);
      for (size_t e = 0; e < 6; ++e) in.rows.moment[e].push_back(m[e]);
    }
  }
  return in;
}

// A scene's tree at leaf size 16 with its node boxes and rows: what a
// budget reads (which must not outlive it)
struct BudgetInputs {
  static constexpr int kLeafSize = 16;
  NormalSplitTree split;
  NodeBoxes boxes;
  RowInputs in;
  MixedPairBudget budget(double tolerance, double cap) const {
    return MixedPairBudget(split.tree, boxes, in.rows, in.weights, tolerance,
                           kMixedCheckLeafPairs * kLeafSize * kLeafSize, cap);
  }
};
inline BudgetInputs budgetInputs(const Patches& p, bool moments = false) {
  BudgetInputs b;
  b.split = normalSplitTree(p.centre, p.normal, BudgetInputs::kLeafSize);
  b.boxes = nodeBoxes(b.split.tree, p.centre, p.normal);
  b.in = rowInputs(p, b.split.tree, moments);
  return b;
}

}  // namespace radfmm::testing
