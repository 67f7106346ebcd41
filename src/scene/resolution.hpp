#pragma once
// How finely each shape is cut: every shape type has an integer resolution
// level whose triangle count grows with it (sphere: frequency f, 20 f^2;
// quad: cells along the longer side, 2 u v; disk: rings m, 6 m^2; box: cells
// along the longest edge; mesh: splits s, 4^s F0). Choosing the levels for a
// requested total N is the allocation below.

#include <string>
#include <vector>

#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

double shapeArea(const ShapeSpec& shape);  // of the exact surface (sphere 4 pi r^2, ...)
int minLevel(const ShapeSpec& shape);
Index triangleCount(const ShapeSpec& shape, int level);
std::string levelDetail(const ShapeSpec& shape, int level);  // "icosphere f=12"
SceneMesh buildShape(const ShapeSpec& shape, int level);

// The levels for about `n` triangles in all, shared by area.
//  1. Each shape takes the level whose count is nearest its share
//     n * area_s / total area.
//  2. Counts come in coarse steps (a sphere jumps from 180 to 320), so the
//     total can miss n by far. While it is more than kAllocationTolerance
//     off, take the one-level move that brings the total closer to n at the
//     least cost per triangle, the cost of a shape being its area weight
//     times log(count / share)^2. Moves first shift interchangeable shapes
//     (same type, level and counts, areas within 5%) together, so that a
//     symmetric scene stays symmetric; only if that cannot get within the
//     tolerance do single shapes move alone. The total gets strictly closer with each move, so
//     this ends; equal costs go to the lower shape index.
// Deterministic.
std::vector<int> chooseLevels(const std::vector<ShapeSpec>& shapes, Index n);

// Stop refining the allocation once the total is this close to n (half the
// 10% a generation report flags).
inline constexpr double kAllocationTolerance = 0.05;

}  // namespace radfmm
