#pragma once
// Which form factor a run uses (issues 4 and 15; method.md, section 1):
//
//   point    Eq. (2), centre to centre, for every pair: the seed's rule, kept
//            to reproduce it. It overestimates close facing pairs across
//            concave edges (row sums up to 1.2-1.35 in a closed cube).
//   polygon  (default) each pair gets the cheapest of three rules whose
//            modelled relative error is below --near-tol EPS (issue 15):
//              exact      the point-to-triangle closed form
//                         (kernel/polygon_form_factor), closer than
//                         NearRadii::exact source sizes, stored in setup;
//              quadrature Eq. (2) over the source triangle (kernel/
//                         triangle_quadrature): Dunavant's 6 points, error
//                         kBandErrorConstant (size / d)^5, inside the fine
//                         radius (methods/near_band.hpp), Strang and Fix's
//                         4 points, error (size / d)^4, beyond it, and the
//                         moment rule (the kernel's second-order Taylor
//                         term over the triangle), error (size / d)^3,
//                         beyond the moment radius, up to
//                         NearRadii::bandAt(size) sizes, evaluated on the
//                         fly;
//              point      Eq. (2) beyond, error kPointErrorConstant (size / d)^2,
//                         near-tol at NearRadii::band sizes for sources of
//                         kBandGrowthLength or larger, tighter for smaller
//                         ones (the band grows as size^(-2/3)), so that the
//                         errors fall as the mesh is refined.
//            With --polygon-threshold T instead (the rule of issue 4, kept
//            for the experiments that reproduce it): exact below T sizes,
//            point beyond, no band.
//
// The receiver stays a point (its centre) in every rule: the exact rule
// itself is from the centre, and with every pair exact the closed forms are
// met to 0.001-0.04% (issue 15), so the receiver's own discretisation is not
// what limits the accuracy.

#include <string>

namespace radfmm {

enum class FormFactorRule { Point, Polygon };

// What the polygon rule uses beyond the moment radius (nearMomentRadius):
//   Point   (default) the moment rule out to NearRadii::bandAt(size) sizes,
//           Eq. (2) beyond: the band's edge, where the rule jumps by the
//           point rule's modelled error;
//   Moment  the moment rule at every distance beyond it, no edge (issue 11:
//           the band's pairs grow as N^(5/3), and an edge at a pair distance
//           cannot be carried by a far-field expansion). The methods then
//           compute the moment rule for every pair (point + 1/2 H : M, M the
//           source triangle's second moment), and the near correction C
//           holds the rule inside the moment radius minus it (exact and
//           the 6- and 4-point rules, precomputed: NearBase::Moment).
//           direct and mlfmm only (mlfmm's far field takes M in its P2M).
//           The base's moment term is ramped off inside a source size
//           (momentRamp, kernel/triangle_quadrature.hpp): it grows as
//           (size / r)^2 times the pair's factor, and at stacked facing
//           surfaces float would lose the pair to it. What the point base
//           itself loses there in float (its F is large: about 1e-4 of
//           the rows at plates 1e-3 apart, test_far_rule) stays, as under
//           either far rule; --precision double there.
enum class FarRule { Point, Moment };
FarRule parseFarRule(const std::string& name);  // "point" | "moment"
const char* farRuleName(FarRule rule);

FormFactorRule parseFormFactorRule(const std::string& name);  // "point" | "polygon"
const char* formFactorRuleName(FormFactorRule rule);

// The fixed threshold of issue 4, in source sizes (longest edge).
extern const double kDefaultPolygonThreshold;
// The default --near-tol, chosen by measurement (see the .cpp).
extern const double kDefaultNearTol;
// The error models' constants: the largest |rule - exact| / exact times
// (d / size)^p measured over random triangles facing a receiver
// (tests/test_triangle_quadrature.cpp asserts them).
extern const double kPointErrorConstant;  // p = 2
extern const double kBandErrorConstant;   // p = 5
// The band's outer radius grows for sources smaller than
// kBandGrowthLength (kernel-frame units: the scene's largest half-extent is
// 1) as (kBandGrowthLength / size)^kBandGrowthExponent: the point rule's
// modelled error at the band's edge is then near-tol * (size /
// kBandGrowthLength)^(4/3), a tolerance that tightens as the mesh is
// refined, so that errors fall with N instead of stalling (issue 15, part 4;
// the .cpp has the measurements).
extern const double kBandGrowthLength;
extern const double kBandGrowthExponent;
// Below this many sizes the exact rule is used at any tolerance: adjacent
// and overlapping-in-projection triangles, where no smooth-kernel
// quadrature is accurate.
extern const double kMinExactRadius;

struct FormFactorOptions {
  FormFactorRule rule = FormFactorRule::Polygon;
  // > 0: the fixed rule of issue 4 (exact below threshold source sizes,
  // point beyond; infinity: every pair exact, O(N^2) memory). 0: the
  // tolerance rule at nearTol.
  double threshold = 0.0;
  double nearTol = kDefaultNearTol;
  FarRule farRule = FarRule::Point;  // beyond the moment radius (polygon, tolerance rule only)
};

// The radii, in source sizes, of the rules at the options given: exact
// below `exact`, quadrature in [exact, bandAt(size)), point beyond (band ==
// exact: no quadrature band).
struct NearRadii {
  double exact = 0.0;
  double band = 0.0;
  // The band's radius grows for sources smaller than growthLength (kernel
  // frame units): band * (growthLength / size)^growthExponent sizes
  // (kBandGrowthLength, kBandGrowthExponent; 0 with --polygon-threshold).
  double growthLength = 0.0;
  double growthExponent = 0.0;
  // The band's outer radius, in sizes, for a source of this size (kernel
  // frame units): at least `band`.
  double bandAt(double size) const;
};
NearRadii nearRadii(const FormFactorOptions& options);

// The options from their CLI spellings: an InputError naming --form-factor,
// --polygon-threshold (> 0, inf allowed) or --near-tol (in (0, 1)).
// threshold <= 0 or NaN means "not given".
FormFactorOptions parseFormFactorOptions(const std::string& rule, double threshold,
                                         double nearTol = kDefaultNearTol,
                                         const std::string& farRule = "point");

// An InputError unless the far rule fits the rest of the options (moment:
// the polygon rule by --near-tol, with a quadrature band).
void checkFarRule(const FormFactorOptions& options);

// Whether the operators compute the moment rule for every pair (FarRule::Moment)
inline bool momentBase(const FormFactorOptions& o) { return o.farRule == FarRule::Moment; }

// Whether the rule has a band with an edge, which mlfmm carries or sums
// (methods/band_model.hpp): the polygon rule by --near-tol with a
// quadrature band, under FarRule::Point.
bool hasBandEdge(const FormFactorOptions& o);

}  // namespace radfmm
