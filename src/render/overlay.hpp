#pragma once
// What is drawn over or into a rendering besides the scene's own colours:
// lines (box wireframes, surface edges, normals), extra solid triangles
// (check triangles drawn as small tiles), and per-patch emphasis (patches
// dimmed, or drawn in a fixed colour). All colours are display values in
// [0, 1]; positions are world coordinates.
//
// Lines are rasterised over the image after the primary rays, with a depth
// test against each pixel's hit distance (render/line_raster.hpp): where the
// scene is in front, or the line is on the far side of a wireframe surface,
// it is drawn faint instead of hidden, so that a wireframe keeps its shape. Solid triangles are
// real geometry: they are traced with the scene and hide what is behind them.

#include <array>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

struct OverlaySegment {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  Vec3 colour = Vec3::Ones();
  // For lines of a closed surface (a wireframe sphere): the surface's
  // outward direction there. Where it points away from the eye the line is
  // on the far side and is drawn faint, so the near side reads. Zero: none.
  Vec3 outward = Vec3::Zero();
};

struct OverlayTriangle {
  std::array<Vec3, 3> vertex;
  Vec3 colour = Vec3::Ones();
};

struct Overlay {
  std::vector<OverlaySegment> segments;
  std::vector<OverlayTriangle> triangles;
  // #N factors on each patch's display colour (empty: all 1).
  Eigen::VectorXd patchBrightness;
  // Patches shown in a fixed display colour instead of their own.
  std::vector<std::pair<Index, Vec3>> patchColours;
  // When not empty, only these patches are traced; the rest of the scene is
  // left out (it would hide surfaces around a box behind the walls).
  std::vector<Index> onlyPatches;

  void add(const Overlay& other);
};

// The 12 edges of the axis-aligned box [lo, hi].
std::vector<OverlaySegment> boxEdges(const Vec3& lo, const Vec3& hi, const Vec3& colour);

}  // namespace radfmm
