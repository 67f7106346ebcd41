#pragma once
// The middle band of the near field (issue 15), evaluated on the fly:
//
//   y_i += sum_{j in band(i)} (F_quad_ij - F_point_ij) x_j,
//   band(i) = { j : inner * size_j <= |c_i - c_j| < outer * size_j },
//
// where F_quad is the source-triangle quadrature of kernel/triangle_quadrature
// and F_point Eq. (2). Nothing per pair is stored: sources are sorted along
// a Morton curve into blocks of kBandBlock with bounding boxes, a receiver
// skips whole blocks that are out of reach, behind its tangent plane, or
// coplanar-behind (a flat wall's own blocks), and the surviving blocks run a
// vectorised loop of 1 + kBandPoints kernel evaluations per pair with the
// band as a mask. The same correction is added to every method, so the
// methods differ from direct only by their far-field approximation of
// Eq. (2).

#include <memory>
#include <vector>

#include "methods/direct.hpp"
#include "scene/patches.hpp"

namespace radfmm {

class NearBand {
 public:
  virtual ~NearBand() = default;
  // y += band correction of x (both #N by 3, patch order).
  virtual void addTo(const RgbField& x, RgbField& y) const = 0;
  // Pairs in the band with a non-zero kernel (counted in setup).
  virtual Index pairs() const = 0;
  virtual std::size_t bytes() const = 0;
  virtual double setupSeconds() const = 0;
};

// inner < outer, in source sizes (longest edges); inner may be 0.
std::unique_ptr<NearBand> makeNearBand(const Patches& patches, double inner, double outer,
                                       Precision precision);

}  // namespace radfmm
