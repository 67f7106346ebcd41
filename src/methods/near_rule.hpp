#pragma once
// The form factor one pair gets under --form-factor polygon, as the
// operators compose it (issue 15; methods/near_field_correction.hpp and
// methods/near_band.hpp): by the distance r between the receiver's centre
// and the source's, in source sizes (longest edges, kernel frame),
//
//   r < exact                the exact point-to-triangle factor,
//   exact <= r < fine        the 6-point source rule,
//   fine  <= r < mid         the 4-point outer rule,
//   mid   <= r < bandAt(s)   the moment rule,
//   beyond                   Eq. (2), the point rule
//
// (with FarRule::Moment the moment rule at every r >= mid). The operators
// reach it as base + band (quadrature - base) + exact (exact - 6-point),
// base the point rule (with the moment rule for every pair, FarRule::Moment
// or mlfmm carrying the band: base + C, C the rule minus the moment rule
// inside the moment radius); this is the same rule pair by pair, for what needs one
// pair's factor: direct's scalar band rows and the visibility correction,
// whose -(1 - V) F must remove what the operator adds.

#include "methods/form_factor_rule.hpp"

namespace radfmm {

struct NearRule {
  NearRadii radii;
  double fine = 0.0;  // nearFineRadius
  double mid = 0.0;   // nearMomentRadius
  bool momentFar = false;  // FarRule::Moment: no band edge, the moment rule beyond mid

  explicit NearRule(const FormFactorOptions& options);

  // The band's outer radius for a source of this size, in the size's units
  // (the moment radius with FarRule::Moment: the band holds only the 6- and
  // 4-point rules, the base the moment rule beyond).
  double reach(double size) const { return (momentFar ? mid : radii.bandAt(size)) * size; }

  // The quadrature rule of the band for a pair at squared distance r2 < reach^2
  // (6-point, outer or moment by r2); receiver point x, normal n; source
  // triangle v, unit normal nj, area and size, all in the kernel frame.
  double band(const double x[3], const double n[3], const double v[9], const double nj[3],
              double area, double size, double r2) const;

  // The whole rule above for one pair (c: the source's centre), kernel
  // frame. exactPair: whether the pair is closer than the exact radius as
  // the exact correction decides it (in world coordinates,
  // NearFieldCorrection's search), so that a pair on the radius takes the
  // side the operator put it on.
  double formFactor(const double x[3], const double n[3], const double v[9], const double c[3],
                    const double nj[3], double area, double size, bool exactPair) const;
};

}  // namespace radfmm
