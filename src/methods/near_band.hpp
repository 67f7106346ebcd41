#pragma once
// The middle band of the near field (issue 15), evaluated on the fly:
//
//   y_i += sum_{j in band(i)} (F_quad_ij - F_point_ij) x_j,
//   band(i) = { j : inner * size_j <= |c_i - c_j| < outer(size_j) * size_j },
//
// with outer(size) = NearRadii::bandAt (growing for small sources),
//
// where F_quad is a source-triangle rule of kernel/triangle_quadrature
// (the 6-point rule closer than fine * size_j, the 4-point outer rule
// closer than mid * size_j, the moment rule beyond) and F_point Eq. (2). Nothing per pair is stored: sources are
// sorted along a Morton curve into blocks of kBandBlock with bounding
// boxes; setup lists, per receiver, the blocks that have pairs in the band
// (skipping blocks out of reach, behind its tangent plane,
// coplanar-behind: a flat wall's own blocks, or of one shape that cannot
// face the receiver's: a sphere's own blocks), found per tile of receivers
// box against box and then per receiver; an apply runs over each
// receiver's list a fixed-length vectorised loop per rule (7 kernel
// evaluations a pair for the 6-point rule, 4 for the outer rule, one and a
// 3x3 product for the moment rule; a block with pairs on both sides of a
// radius runs both loops) with the band as
// a mask, into per-lane sums reduced once per receiver. The lists are
// indices (4 bytes a visit; 1.4 million visits for 17 million band pairs
// on scene B at N = 20,000), not pairs. The same correction is added to every method, so the
// methods differ from direct only by their far-field approximation of
// Eq. (2).

#include <memory>
#include <vector>

#include "methods/direct.hpp"
#include "methods/form_factor_rule.hpp"
#include "scene/patches.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {

class NearBand {
 public:
  virtual ~NearBand() = default;
  // y += band correction of x (both #N by 3, patch order).
  virtual void addTo(const RgbField& x, RgbField& y) const = 0;
  // Pairs in the band with a non-zero kernel (counted in setup).
  virtual Index pairs() const = 0;
  // Receiver-source candidates left out because their shapes cannot face
  // each other (visibility/shape_facing.hpp): every rule of the band is 0
  // there (up to rounding slack: visibility/shape_geometry.hpp). A
  // candidate is a source in a block within the band's reach of the
  // receiver (or of its tile, when the tile has one shape), not
  // necessarily in the band: counting the band's pairs among them would
  // cost what skipping them saves.
  virtual Index candidatesZeroByShape() const = 0;
  virtual std::size_t bytes() const = 0;
  virtual double setupSeconds() const = 0;
};

// The outer rule's error model: the largest |rule - exact| / exact times
// (d / size)^4 measured over random triangles facing a receiver
// (tests/test_triangle_quadrature.cpp asserts it).
extern const double kOuterErrorConstant;

// The moment rule's error model: the same with (d / size)^3.
extern const double kMomentErrorConstant;

// The radius, in source sizes, beyond which the outer 4-point rule meets
// options.nearTol: (kOuterErrorConstant / eps)^(1/4), clamped to
// [NearRadii::exact, NearRadii::band] of nearRadii(options) (the 6-point
// rule in [exact, fine), the 4-point rule in [fine, band)). At the default
// 1e-2 it is the exact radius: the whole band uses the 4-point rule.
double nearFineRadius(const FormFactorOptions& options);

// The radius, in source sizes, beyond which the moment rule meets
// options.nearTol: (kMomentErrorConstant / eps)^(1/3), clamped to
// [nearFineRadius, NearRadii::band] (the 4-point rule in [fine, mid), the
// moment rule in [mid, bandAt(size))).
double nearMomentRadius(const FormFactorOptions& options);

// inner <= fine <= mid < outer.band, in source sizes (longest edges); inner
// may be 0; each source's outer radius is outer.bandAt(its size). rows: the
// receivers addTo corrects (all of them, or one MPI rank's share; the other
// rows of y are left as they are, and pairs() counts the share's pairs).
// A receiver's sum is the same, to the bit, whatever the share: its visits
// and their order depend only on its tile and itself. facing: null, or the
// shape pairs whose blocks a receiver skips (a block of sources of one shape
// that cannot face the receiver's). An operator with the moment rule as
// its base (FarRule::Moment, or mlfmm carrying the band) needs no band:
// what is left of it, inside the moment radius, is in C
// (near_field_correction.hpp, NearBase::Moment).
std::unique_ptr<NearBand> makeNearBand(const Patches& patches, double inner, double fine,
                                       double mid, const NearRadii& outer, Precision precision,
                                       RowRange rows = {}, const ShapeFacing* facing = nullptr);

}  // namespace radfmm
