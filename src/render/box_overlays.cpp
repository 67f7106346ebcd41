#include "render/box_overlays.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include "core/error.hpp"
#include "methods/box_layout.hpp"
#include "surfaces/box_surfaces.hpp"
#include "surfaces/icosahedral_surface.hpp"

namespace radfmm {

namespace {

// A surface triangle's normal is drawn this many sqrt(area) long.
constexpr double kNormalLength = 0.6;
// icosa-xyz tiles: this fraction of the location's area (a quarter of its
// size), so that the tiles of neighbouring locations stay apart.
constexpr double kTileAreaFraction = 0.08;
// icosa-xyz: the location sphere's edges at this brightness (context only).
constexpr double kFaintLine = 0.45;
// An icosahedral sample must sit within this fraction of the radius of its
// triangle's pushed centroid, or the surface is not what it is drawn as.
constexpr double kSampleTolerance = 1e-6;
const std::array<Vec3, 3> kAxisColours = {Vec3(0.95, 0.15, 0.1), Vec3(0.1, 0.85, 0.2),
                                          Vec3(0.2, 0.4, 1.0)};

using Triangles = Eigen::Matrix<double, Eigen::Dynamic, 9>;

// Kernel frame (methods/box_layout.hpp) to world coordinates.
struct WorldFromKernel {
  KernelFrame frame;
  Vec3 point(const Vec3& p) const { return frame.origin + frame.scale * p; }
  double length(double l) const { return frame.scale * l; }
};

Vec3 rowVec(const Vec3Field& m, Index i) { return m.row(i).transpose(); }

// The flat triangles of a sampled icosahedral surface (its centre, radius and
// level read back from the samples and checked against them).
Triangles icosahedralTrianglesOf(const Surface& s) {
  const Index n = s.size();
  int level = 0;
  Index count = 20;
  while (count < n) {
    count *= 4;
    ++level;
  }
  if (count != n) throw std::logic_error("box overlay: surface is not icosahedral");
  const Vec3 centre = s.centre.colwise().mean().transpose();
  double radius = 0.0;
  for (Index i = 0; i < n; ++i) radius += (rowVec(s.centre, i) - centre).norm() / n;
  const Triangles t = icosahedralTriangles(centre, radius, level);
  for (Index i = 0; i < n; ++i) {
    const Vec3 mid =
        (t.row(i).segment<3>(0) + t.row(i).segment<3>(3) + t.row(i).segment<3>(6)).transpose() /
        3.0;
    const Vec3 sample = centre + radius * (mid - centre).normalized();
    if ((sample - rowVec(s.centre, i)).norm() > kSampleTolerance * radius) {
      throw std::logic_error("box overlay: icosahedral samples do not match their triangles");
    }
  }
  return t;
}

// Each triangle's edges, marked with the sphere's outward direction there.
void addEdges(Overlay& o, const Triangles& t, const WorldFromKernel& w, const Vec3& colour) {
  const Vec3 centre = ((t.leftCols<3>() + t.middleCols<3>(3) + t.rightCols<3>()) / 3.0)
                          .colwise()
                          .mean()
                          .transpose();
  for (Index i = 0; i < t.rows(); ++i) {
    const Vec3 mid =
        (t.row(i).segment<3>(0) + t.row(i).segment<3>(3) + t.row(i).segment<3>(6)).transpose() /
        3.0;
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = t.row(i).segment<3>(3 * k).transpose();
      const Vec3 b = t.row(i).segment<3>(3 * ((k + 1) % 3)).transpose();
      o.segments.push_back({w.point(a), w.point(b), colour, mid - centre});
    }
  }
}

// Triangle i's normal as a short line from its centre; `outward` as for edges.
void addNormal(Overlay& o, const Surface& s, Index i, const WorldFromKernel& w, const Vec3& colour,
               const Vec3& outward) {
  const Vec3 c = rowVec(s.centre, i);
  const Vec3 tip = c + kNormalLength * std::sqrt(s.area(i)) * rowVec(s.normal, i);
  o.segments.push_back({w.point(c), w.point(tip), colour, outward});
}

void drawIcosahedral(Overlay& o, const Surface& s, const WorldFromKernel& w) {
  addEdges(o, icosahedralTrianglesOf(s), w, kSurfaceLineColour);
  const Vec3 centre = s.centre.colwise().mean().transpose();
  for (Index i = 0; i < s.size(); ++i) {
    addNormal(o, s, i, w, kSurfaceLineColour, rowVec(s.centre, i) - centre);
  }
}

// Three co-located triangles per location (rows 3i, 3i+1, 3i+2 face x, y, z).
void drawAxisFacing(Overlay& o, const Surface& s, const WorldFromKernel& w) {
  const Index locations = s.size() / 3;
  Surface sphere;
  sphere.centre.resize(locations, 3);
  sphere.normal.resize(locations, 3);
  sphere.area.resize(locations);
  for (Index i = 0; i < locations; ++i) {
    sphere.centre.row(i) = s.centre.row(3 * i);
    sphere.normal.row(i) = s.normal.row(3 * i);
    sphere.area(i) = s.area(3 * i);
  }
  addEdges(o, icosahedralTrianglesOf(sphere), w, kFaintLine * kSurfaceLineColour);
  for (Index row = 0; row < s.size(); ++row) {
    const int axis = static_cast<int>(row % 3);
    const Vec3 u = Vec3::Unit((axis + 1) % 3), v = Vec3::Unit((axis + 2) % 3);
    // An equilateral triangle of the tile's area in the plane normal to the axis
    const double side = std::sqrt(4.0 * kTileAreaFraction * s.area(row) / std::sqrt(3.0));
    const double circumradius = side / std::sqrt(3.0);
    OverlayTriangle tile;
    for (int k = 0; k < 3; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / 3.0;
      tile.vertex[static_cast<size_t>(k)] = w.point(
          rowVec(s.centre, row) + circumradius * (std::cos(angle) * u + std::sin(angle) * v));
    }
    tile.colour = kAxisColours[static_cast<size_t>(axis)];
    o.triangles.push_back(tile);
    // Not faded on the far side: the tiles there are solid and show anyway.
    addNormal(o, s, row, w, kAxisColours[static_cast<size_t>(axis)], Vec3::Zero());
  }
}

int chooseBox(const BoxGrid& grid, const Patches& patches, const std::optional<Vec3>& near) {
  if (near) {
    Index nearest = 0;
    (patches.centre.rowwise() - near->transpose()).rowwise().squaredNorm().minCoeff(&nearest);
    return grid.boxOfPatch[static_cast<size_t>(nearest)];
  }
  int best = 0;
  for (int b = 1; b < grid.boxes(); ++b) {
    if (grid.patchesIn(b) > grid.patchesIn(best)) best = b;
  }
  return best;
}

}  // namespace

Overlay boxGridOverlay(const Patches& patches, int k) {
  const BoxLayout<double> layout = makeBoxLayout<double>(patches, k);
  const BoxGrid& grid = layout.grid;
  const WorldFromKernel w{kernelFrame(patches)};
  // Edges by their lower corner's cell coordinates and axis, each once
  std::set<std::array<int, 4>> edges;
  for (const auto& c : grid.cell) {
    for (int corner = 0; corner < 8; ++corner) {
      const std::array<int, 3> p = {c[0] + (corner & 1), c[1] + ((corner >> 1) & 1),
                                    c[2] + ((corner >> 2) & 1)};
      for (int axis = 0; axis < 3; ++axis) {
        if (p[static_cast<size_t>(axis)] == c[static_cast<size_t>(axis)]) {
          edges.insert({p[0], p[1], p[2], axis});
        }
      }
    }
  }
  Overlay o;
  const double side = 2.0 * grid.halfWidth;
  for (const auto& e : edges) {
    const Vec3 a = grid.lo + side * Vec3(e[0], e[1], e[2]);
    o.segments.push_back({w.point(a), w.point(a + side * Vec3::Unit(e[3])), kBoxLineColour});
  }
  return o;
}

BoxSurfaceKind parseBoxSurfaceKind(const std::string& name, const char* option) {
  for (BoxSurfaceKind k : {BoxSurfaceKind::SProxy, BoxSurfaceKind::SCheck, BoxSurfaceKind::RProxy,
                           BoxSurfaceKind::RCheck}) {
    if (name == boxSurfaceName(k)) return k;
  }
  throw InputError(
      fmt::format("{}: '{}' is not one of s-proxy, s-check, r-proxy, r-check", option, name));
}

const char* boxSurfaceName(BoxSurfaceKind kind) {
  switch (kind) {
    case BoxSurfaceKind::SProxy:
      return "s-proxy";
    case BoxSurfaceKind::SCheck:
      return "s-check";
    case BoxSurfaceKind::RProxy:
      return "r-proxy";
    case BoxSurfaceKind::RCheck:
      return "r-check";
  }
  throw std::logic_error("boxSurfaceName: unknown kind");
}

BoxSurfaceView boxSurfaceView(const Patches& patches, int k, const std::optional<Vec3>& near,
                              BoxSurfaceKind kind, const SurfaceOptions& options, bool context) {
  validate(options);
  const BoxLayout<double> layout = makeBoxLayout<double>(patches, k);
  const BoxGrid& grid = layout.grid;
  const WorldFromKernel w{kernelFrame(patches)};
  BoxSurfaceView view;
  view.box = chooseBox(grid, patches, near);
  const int b = view.box;
  view.boxPatches = grid.patchesIn(b);
  const BoxPatches box{grid.centre(b), grid.halfWidth, layout.boxSurface(b)};

  // The box: its patches alone, or at full brightness in the dimmed scene; its cube
  Overlay& o = view.overlay;
  const auto patchId = [&](Index row) {
    return grid.order[static_cast<size_t>(layout.begin(b) + row)];
  };
  if (context) {
    o.patchBrightness = Eigen::VectorXd::Constant(patches.size(), kContextBrightness);
    for (Index r = 0; r < view.boxPatches; ++r) o.patchBrightness(patchId(r)) = 1.0;
  } else {
    for (Index r = 0; r < view.boxPatches; ++r) o.onlyPatches.push_back(patchId(r));
  }
  const Vec3 half = Vec3::Constant(grid.halfWidth);
  for (const OverlaySegment& e :
       boxEdges(grid.centre(b) - half, grid.centre(b) + half, kBoxLineColour)) {
    o.segments.push_back({w.point(e.a), w.point(e.b), e.colour});
  }

  // The surface, built as the methods build it, drawn by its kind of strategy
  Surface s;
  bool subset = false, axisFacing = false;
  switch (kind) {
    case BoxSurfaceKind::SProxy:
      s = makeSProxy(options, box);
      view.strategy = strategyName(options.sProxy);
      subset = options.sProxy == SProxyStrategy::Subset;
      break;
    case BoxSurfaceKind::SCheck:
      s = makeSCheck(options, box);
      view.strategy = strategyName(options.sCheck);
      axisFacing = options.sCheck == SCheckStrategy::IcosaXyz;
      break;
    case BoxSurfaceKind::RProxy:
      s = makeRProxy(options, box);
      view.strategy = strategyName(options.rProxy);
      break;
    case BoxSurfaceKind::RCheck:
      s = makeRCheck(options, box);
      view.strategy = strategyName(options.rCheck);
      subset = options.rCheck == RCheckStrategy::Subset;
      break;
  }
  view.triangles = s.size();
  if (subset) {
    for (Index pick : s.patch) o.patchColours.emplace_back(patchId(pick), kPickColour);
  } else if (axisFacing) {
    drawAxisFacing(o, s, w);
  } else {
    drawIcosahedral(o, s, w);
  }

  // What a framing camera must see: the cube and every drawn point
  const Vec3 centre = w.point(grid.centre(b));
  double radius = w.length(grid.outerRadius());
  for (const OverlaySegment& e : o.segments) {
    radius = std::max({radius, (e.a - centre).norm(), (e.b - centre).norm()});
  }
  view.focusCentre = centre;
  view.focusRadius = radius;
  return view;
}

}  // namespace radfmm
