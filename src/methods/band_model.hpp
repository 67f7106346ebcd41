#pragma once
// How mlfmm sums the polygon rule's band under the default far rule
// (FarRule::Point; methods/form_factor_rule.hpp, near_band.hpp). Between the
// moment radius and the band's edge (NearRadii::bandAt, about 55 sizes on
// scene B at N = 1e6) the rule is the moment rule, Eq. (2) beyond: an edge at
// a pair distance, which no far-field expansion carries.
//
//   Sum    the band added pair by pair on top of Eq. (2) for every pair
//          (near_band.hpp): exact to the rule, but its pairs grow as
//          N^(5/3) (12,585 a patch on B at 1e6: 3.6 GB, 5.9 s an apply).
//   Carry  (default) the far field carries the moment rule (P2M with the
//          sources' second moments, as under FarRule::Moment), and so do the
//          P2P leaf pairs closer than some source's band edge; P2P leaf
//          pairs farther than every source's edge take Eq. (2), the rule
//          there. What is left of the band, inside the moment radius, is
//          precomputed in C (near_field_correction.hpp, NearBase::Moment):
//          a few pairs a patch. What differs from the rule is the far
//          field's pairs beyond the edge, and those of P2P leaf pairs near
//          some edge, which get the moment rule instead of Eq. (2): per
//          pair at most the point rule's modelled error at
//          the edge (near-tol, tightened for small sources), the rule's own
//          tolerance, and the moment rule is the more accurate of the two.
//          mlfmm's sampled error, against direct with the rule, includes it.
//
// The moment term is ramped off inside a source size (kernel/
// triangle_quadrature.hpp, momentRamp), so that stacked facing surfaces
// keep float's precision, and far passes are refused closer than that
// (FarCosts::minFarGap).
//
// Carry applies to mlfmm without visibility (the visibility correction
// removes the rule's F pair by pair); elsewhere the band is summed.

#include <span>
#include <string>
#include <utility>

#include "boxes/box_tree.hpp"
#include "boxes/interaction_lists.hpp"
#include "core/types.hpp"

namespace radfmm {

enum class BandModel { Carry, Sum };
BandModel parseBandModel(const std::string& name);  // "carry" | "sum"; InputError naming --band
const char* bandModelName(BandModel model);

// A P2P list split at the band's edge: `moment` the entries some pair of
// which may be closer than its source's edge, `point` the others (every
// pair there at least its source's edge apart, so Eq. (2) is the rule).
struct SplitDirectList {
  InteractionList moment;
  InteractionList point;
};

// reach: #N by 1, each sorted row's band edge (NearRadii::bandAt(size) *
// size, kernel frame, like the tree). A pair is judged by the distance
// between the two nodes' cubes, which no pair of their centres is closer
// than.
SplitDirectList splitAtBandEdge(const InteractionList& direct, const BoxTree& tree,
                                std::span<const double> reach);

}  // namespace radfmm
