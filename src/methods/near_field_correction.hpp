#pragma once
// The exact near field (issue 4) as a correction on top of any method:
//
//   F_polygon x = F_point x + C x,   C_ij = F_exact(c_i, n_i -> T_j) - F_point_ij
//
// over the near pairs |c_i - c_j| < threshold * size_j, zero elsewhere.
// Every method keeps its vectorised point-rule loop and adds C x, a sparse
// product precomputed in setup (C does not depend on the radiosities). For
// the direct sum that is exact for the near pairs; a fast method holds most
// near pairs in its P2P (exact after C), but where its boxes are narrower
// than threshold * size some near pairs sit in far boxes, and there the
// result is their far-field approximation plus C (the approximation's error
// stays, the point rule's does not). Each fast method is compared with a
// direct method through the same C.

#include <memory>
#include <vector>

#include <Eigen/SparseCore>

#include "methods/direct.hpp"
#include "methods/form_factor_rule.hpp"
#include "methods/gather_operator.hpp"
#include "methods/near_rule.hpp"
#include "scene/patches.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

struct NearFieldCorrection {
  Eigen::SparseMatrix<double, Eigen::RowMajor> c;  // #rows by N
  double threshold = 0.0;
  // Pairs within the threshold whose shapes may face each other (all of
  // them without a ShapeFacing); C stores those where the rules differ
  Index candidatePairs = 0;
  // Per receiver, the sources of its search neighbourhood that were not
  // looked at, their shape being one that cannot face the receiver's
  // (visibility/shape_facing.hpp; both rules are 0 there): skipped by runs
  // of one shape, not tested for nearness, so at least as many as the near
  // pairs among them (the receiver itself included when its shape cannot
  // face itself, as the band's count does)
  Index zeroByShapeCandidates = 0;
  double setupSeconds = 0.0;

  Index pairs() const { return c.nonZeros(); }
  std::size_t bytes() const;
};

// What C corrects: Eq. (2) (issue 4's rule), or the band's quadrature
// (the tolerance rule, whose band runs under C: C_ij = exact - quadrature),
// or the moment rule of an operator that computes it for every pair
// (FarRule::Moment, or mlfmm carrying the band, band_model.hpp): C then
// holds the whole rule inside the moment radius, the band's part too,
// C_ij = exact - base closer than the exact radius (world coordinates,
// as the search decides) and 6- or 4-point quadrature - base beyond
// (NearRule::band), so that no band is evaluated on the fly; the base is
// Eq. (2) plus the moment term ramped by momentRamp (kernel/
// triangle_quadrature.hpp), as the operators compute it.
enum class NearBase { Point, Quadrature, Moment };

// C for receivers `rows` (all patches when empty), in the order given.
// Throws InputError when the pairs would not fit in memory (threshold too
// large for N), before allocating them.
// facing: null, or the shape pairs whose patch pairs are skipped.
// With NearBase::Moment, threshold is the moment radius and rule the
// near rule it composes (its exact, fine and moment radii).
NearFieldCorrection makeNearFieldCorrection(const Patches& patches, double threshold,
                                            const std::vector<Index>& rows = {},
                                            NearBase base = NearBase::Point,
                                            const ShapeFacing* facing = nullptr,
                                            const NearRule* rule = nullptr);

// The longest edge of each triangle: the "size" the threshold counts in. #N.
Eigen::VectorXd triangleSizes(const Patches& patches);

// `inner` (a point-rule operator) plus C x, timed as the stage "near-exact".
std::unique_ptr<GatherOperator> withExactNearField(std::unique_ptr<GatherOperator> inner,
                                                   NearFieldCorrection correction);

// `inner` (a point-rule operator) with the near field of `options` (rule
// polygon): C over the exact radius of nearRadii(options), and with the
// tolerance rule the quadrature band (methods/near_band) on the fly, timed
// as "near-band" (with a moment base, FarRule::Moment or carriedBand, C
// alone over the moment radius, NearBase::Moment: its metrics'
// near_exact_pairs then count the band's pairs too, near_band_in_c says
// so). Both skip the pairs of shapes that cannot face each other
// (zero under every rule, up to the rounding slack of
// visibility/shape_geometry.hpp). Every method gets the same two
// corrections, so a fast method differs from direct only by its far-field
// approximation of Eq. (2).
// rows: the receivers both corrections are built and applied for, those
// `inner` computes (all, or one MPI rank's share of direct's rows,
// parallel/distributed_rows.hpp); each row's correction is the same to the
// bit whatever the share, and the counts in parameters() are the share's.
// facing: shapeFacing(patches) when the caller has it, else computed here.
// carriedBand: `inner` computes the moment rule for every pair closer than
// its source's band edge (mlfmm carrying the band, methods/band_model.hpp),
// so what is left of the band is inside the moment radius, in C, as under
// FarRule::Moment.
std::unique_ptr<GatherOperator> withNearField(std::unique_ptr<GatherOperator> inner,
                                              const Patches& patches,
                                              const FormFactorOptions& options,
                                              Precision precision, RowRange rows = {},
                                              const ShapeFacing* facing = nullptr,
                                              bool carriedBand = false);

}  // namespace radfmm
