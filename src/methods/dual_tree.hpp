#pragma once
// The dual-tree traversal of mlfmm (issue 11, parts 4-5; method.md,
// section 5): from every pair of normal-class roots, a pair of nodes
// (target T, source S) is
//
//   dropped      when it is zero by its shapes (methods/zero_by_shape.hpp,
//                when given: before the bounds, screens and budget), or
//                Zero (boxes/admissibility.hpp): exact and free
//   far          when it is Facing and well separated: the cells' bounding
//                spheres satisfy sqrt(3) (h_T + h_S) <= theta |c_T - c_S|;
//                by the cheapest of M2L (P^2 tensor evaluations, P the
//                interpolation points per node), M2P (T a leaf: |T| P), P2L
//                (S a leaf: |S| P), or P2P (|T| |S| pairs, exact for it)
//   admitted     when it is Mixed and a MixedPairBudget is given
//                (methods/mixed_pairs.hpp) whose screen or exact check
//                admits it: as zero (dropped) or, if separated with a far
//                pass cheaper than P2P, as smooth (far, as a facing pair)
//   direct (P2P) when both are leaves (Mixed, or Facing but near)
//   refined      otherwise: the node with the larger cell is split (both
//                when equal), and the children's pairs are classified anew
//
// Pairs are visited breadth first (coarsest first). With a budget, `order`
// decides which mixed pairs get it first: BreadthFirst in that visiting
// order, SavedWorkPerError by work saved per unit of error
// (methods/mixed_order.hpp: a survey, a plan, then this traversal admitting
// the plan). Without a budget the lists do not depend on the order. Every
// patch pair (i, j) of the scene, i = j included, is in exactly one
// dropped, admitted, far or direct node pair (the counts add up to N^2).

#include <utility>
#include <span>
#include <vector>

#include "boxes/admissibility.hpp"
#include "boxes/interaction_lists.hpp"
#include "boxes/normal_split.hpp"
#include "methods/mixed_order.hpp"
#include "methods/mixed_pairs.hpp"
#include "methods/zero_by_shape.hpp"

namespace radfmm {

// One evaluation of the tensor kernel (10) (3x3, three channels) costs
// about twice the flops of one P2P pair of Eq. (2): the unit of the cost
// choice between the far passes and P2P.
constexpr double kTensorCostPerPair = 2.0;

// What the far passes cost, in P2P pairs: one tensor evaluation (M2P and
// P2L evaluate |T| P or |S| P of them, an M2L made on the fly P^2), and
// an M2L entry's share of that where its operator is precomputed
// (m2lShare < 1: mlfmm's --m2l per-offset).
struct FarCosts {
  double tensor;
  double m2lShare;
  // Whether P2L may be chosen (mlfmm's sources with moments have no P2L)
  bool p2l = true;
  // Empty, or per source node the least distance between the two nodes'
  // cubes for a far pass (mlfmm's sources with moments: kMomentRampOuter
  // times the node's largest triangle, so that every far pair has the
  // whole moment term, as P2M gives it; kernel/triangle_quadrature's
  // momentRamp). Closer pairs are refined as if not separated.
  std::span<const double> minFarGap;
  // From a tensor cost alone (what the tests ask for): M2L on the fly
  FarCosts(double tensorCost = kTensorCostPerPair, double m2lShareOfTensors = 1.0)  // NOLINT: implicit
      : tensor(tensorCost), m2lShare(m2lShareOfTensors) {}
  double m2l(int points) const {
    return m2lShare * tensor * static_cast<double>(points) * static_cast<double>(points);
  }
};

struct DualTreeLists {
  InteractionList far;     // per target node: M2L source nodes, ascending
  InteractionList m2p;     // per target leaf: sources whose multipole its patches gather
  InteractionList p2l;     // per target node: source leaves whose patches its local gathers
  InteractionList direct;  // per target leaf: P2P source nodes (any level), by patch row
  // Patch pairs (receiver, source) in each class: they add up to N^2
  Index zeroPairs = 0, farPairs = 0, directPairs = 0;  // farPairs: M2L, M2P and P2L
  Index directMixedPairs = 0;  // of directPairs: those whose node pair was Mixed
  // Of zeroPairs: those dropped by their shapes (ZeroByShape), and their
  // node pairs, by the class the bounds give them (Facing would be a
  // contradiction: the bounds prove both cosines positive, the shapes that
  // one is not; the metrics show it as a check)
  Index shapeZeroPairs = 0;
  Index shapeZeroNodePairs = 0, shapeZeroBoundsZero = 0, shapeZeroBoundsMixed = 0,
        shapeZeroBoundsFacing = 0;
  // Mixed pairs admitted by the budget: dropped, or through the far field
  // (not in farPairs)
  Index mixedZeroPairs = 0, mixedFarPairs = 0;
  Index hiddenPairs = 0;  // dropped as hidden by visibility (methods/occluded_lists.hpp)
  Index nodePairsVisited = 0;
  // MixedOrder::SavedWorkPerError: the survey's node pairs and candidates (mixed_order.hpp)
  Index surveyNodePairsVisited = 0, mixedCandidates = 0;
  // Wall seconds of the traversal's steps, summed over its chunks
  struct Stages {
    double classifyAndScreen = 0.0;  // parallel: classes, and the mixed pairs' screens
    double reserve = 0.0;            // serial: which screened pairs the exact check gets
    double check = 0.0;              // parallel: the exact checks
    double visit = 0.0;              // serial: admissions, lists, refinement
    double lists = 0.0;              // the lists sorted into compressed rows
    // MixedOrder::SavedWorkPerError (mixed_order.hpp): the survey (a whole
    // traversal), and the plan's parallel screens, parallel exact checks
    // and serial reserves and admissions; the steps above are then the
    // planned traversal's, with no screens
    double survey = 0.0, planScreen = 0.0, planCheck = 0.0, planAdmit = 0.0;
  } stages;
};

// Hidden by visibility (methods/occluded_lists.hpp) is a further class
// of dropped pairs, `hiddenPairs`; without visibility it is 0.

// The cheapest pass for a facing, separated pair (target, source), by the
// costs above: M2L P^2 tensor evaluations, M2P (target a leaf) |T| P, P2L
// (source a leaf) |S| P, P2P |T| |S| pairs.
enum class FarPass { M2L, M2P, P2L, P2P };
FarPass cheapestPass(const BoxTree& tree, int target, int source, int interpolationPoints,
                     const FarCosts& costs);
// The cheapest far pass alone (M2L, M2P or P2L): a mixed pair the budget
// admits as smooth goes through it whatever P2P costs.
FarPass cheapestFarPass(const BoxTree& tree, int target, int source, int interpolationPoints,
                        const FarCosts& costs);

// (target, source) pairs as lists: far sources by node id, direct sources
// by patch row (the P2P loop reads them in that order).
InteractionList farList(std::vector<std::pair<int, int>> pairs, int nodes);
InteractionList directList(std::vector<std::pair<int, int>> pairs, const BoxTree& tree);

// costs: the passes' (FarCosts), a tensor cost alone where a test asks for one. mixed: null
// (every mixed pair refined to P2P, exact) or the budget, which the
// traversal spends in `order`. byShape: null (the bounds alone) or the
// nodes' shapes.
DualTreeLists dualTreeLists(const NormalSplitTree& split, const NodeBoxes& boxes, double theta,
                            int interpolationPoints, const FarCosts& costs = FarCosts(),
                            MixedPairBudget* mixed = nullptr, const ZeroByShape* byShape = nullptr,
                            MixedOrder order = MixedOrder::BreadthFirst);

}  // namespace radfmm
