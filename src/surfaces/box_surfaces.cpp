#include "surfaces/box_surfaces.hpp"

#include <cmath>
#include <stdexcept>

#include "surfaces/covering_subset.hpp"
#include "surfaces/icosahedral_surface.hpp"

namespace radfmm {

namespace {

// xyz normals: an axis offset below this fraction of the radius counts as
// zero (the location lies in the plane through the box centre), so that
// rounding in the sphere's construction cannot pick the sign.
constexpr double kAxisTieFraction = 1e-12;

void checkBox(const BoxPatches& box) {
  if (!(box.halfWidth > 0.0)) throw std::invalid_argument("box surfaces: half-width <= 0");
  if (box.patches.size() == 0) throw std::invalid_argument("box surfaces: box has no patches");
}

// The rows `picks` of the box's patches, remembering where each came from.
Surface subsetSurface(const BoxPatches& box, Index count) {
  const std::vector<Index> picks = coveringSubset(box.patches, count, box.halfWidth);
  const Index n = static_cast<Index>(picks.size());
  Surface s;
  s.centre.resize(n, 3);
  s.normal.resize(n, 3);
  s.area.resize(n);
  for (Index k = 0; k < n; ++k) {
    const Index i = picks[static_cast<std::size_t>(k)];
    s.centre.row(k) = box.patches.centre.row(i);
    s.normal.row(k) = box.patches.normal.row(i);
    s.area(k) = box.patches.area(i);
  }
  s.patch = picks;
  return s;
}

Surface tightIcosahedral(const BoxPatches& box, Index count) {
  const Sphere sphere = tightSphere(box.patches);
  return icosahedralSurface(sphere.centre, sphere.radius, icosahedralLevelFor(count), false);
}

Surface aroundBox(const SurfaceOptions& o, const BoxPatches& box, Index count) {
  return icosahedralSurface(box.centre, o.radius * box.halfWidth, icosahedralLevelFor(count), true);
}

// Three co-located triangles per location, one per axis, each facing the box.
Surface axisFacing(const Surface& locations, const Vec3& boxCentre, double radius) {
  const Index n = locations.size();
  Surface s;
  s.centre.resize(3 * n, 3);
  s.normal.setZero(3 * n, 3);
  s.area.resize(3 * n);
  for (Index i = 0; i < n; ++i) {
    const Vec3 offset = locations.centre.row(i).transpose() - boxCentre;
    for (int a = 0; a < 3; ++a) {
      const Index row = 3 * i + a;
      s.centre.row(row) = locations.centre.row(i);
      s.normal(row, a) = offset(a) > kAxisTieFraction * radius ? -1.0 : 1.0;
      s.area(row) = locations.area(i);
    }
  }
  return s;
}

}  // namespace

Sphere tightSphere(const Surface& patches) {
  const Vec3 centroid = patches.centre.colwise().mean().transpose();
  double radius = 0.0;
  for (Index i = 0; i < patches.size(); ++i) {
    const double reach =
        (patches.centre.row(i).transpose() - centroid).norm() + std::sqrt(patches.area(i));
    radius = std::max(radius, reach);
  }
  return {centroid, radius};
}

Surface makeSProxy(const SurfaceOptions& o, const BoxPatches& box) {
  checkBox(box);
  switch (o.sProxy) {
    case SProxyStrategy::Subset:
      return subsetSurface(box, o.proxies);
    case SProxyStrategy::Icosa:
      return tightIcosahedral(box, o.proxies);
  }
  throw std::logic_error("makeSProxy: unknown strategy");
}

Surface makeSCheck(const SurfaceOptions& o, const BoxPatches& box) {
  checkBox(box);
  switch (o.sCheck) {
    case SCheckStrategy::Icosa:
      return aroundBox(o, box, o.checks);
    case SCheckStrategy::IcosaXyz: {
      const Index locations = (o.checks + 2) / 3;  // ceil(M / 3)
      return axisFacing(aroundBox(o, box, locations), box.centre, o.radius * box.halfWidth);
    }
  }
  throw std::logic_error("makeSCheck: unknown strategy");
}

Surface makeRProxy(const SurfaceOptions& o, const BoxPatches& box) {
  checkBox(box);
  switch (o.rProxy) {
    case RProxyStrategy::Icosa:
      return aroundBox(o, box, o.proxies);
  }
  throw std::logic_error("makeRProxy: unknown strategy");
}

Surface makeRCheck(const SurfaceOptions& o, const BoxPatches& box) {
  checkBox(box);
  switch (o.rCheck) {
    case RCheckStrategy::Subset:
      return subsetSurface(box, o.checks);
    case RCheckStrategy::Icosa:
      return tightIcosahedral(box, o.checks);
  }
  throw std::logic_error("makeRCheck: unknown strategy");
}

}  // namespace radfmm
