#pragma once
// Disk patches: m concentric rings on the hexagonal pattern. Ring k (1..m)
// lies between the circles of radius (k-1) R/m and k R/m, with 6k vertices
// on its outer circle (one at angle 0) and 6(2k-1) triangles, so 6 m^2 in
// all, of nearly equal area. The triangles tile the 6m-gon inscribed in the
// disk exactly: its area is 3 m R^2 sin(2 pi / 6m).

#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

inline Index diskTriangles(int rings) { return 6 * static_cast<Index>(rings) * rings; }

// Normals (v1-v0) x (v2-v0) along disk.normal. Triangles ring by ring from
// the centre, each ring counter-clockwise about the normal.
SceneMesh makeDisk(const DiskSpec& disk, int rings);

}  // namespace radfmm
