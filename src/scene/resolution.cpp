#include "scene/resolution.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "scene/disk.hpp"
#include "scene/grid.hpp"
#include "scene/icosphere.hpp"
#include "scene/mesh_file.hpp"

namespace radfmm {

namespace {

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
// C++20 deduces this for aggregates; clang before 17 needs it said
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

std::string openFaces(const BoxSpec& box) {
  std::string names;
  for (int face = 0; face < 6; ++face) {
    if (!box.open[face]) continue;
    if (!names.empty()) names += ' ';
    names += kBoxFaceNames[face];
  }
  return names.empty() ? "" : fmt::format(", open {}", names);
}

// Shapes whose areas differ by less than this (relative) are "about the same
// size" when grouping moves: the Cornell box's walls differ by 2.5%.
constexpr double kSimilarAreaRelative = 0.05;

// The level whose count is nearest `target` (the lower one on a tie).
int nearestLevel(const ShapeSpec& shape, double target) {
  int level = minLevel(shape);
  while (static_cast<double>(triangleCount(shape, level + 1)) <= target) ++level;
  const double below = std::abs(static_cast<double>(triangleCount(shape, level)) - target);
  const double above = std::abs(static_cast<double>(triangleCount(shape, level + 1)) - target);
  return above < below ? level + 1 : level;
}

}  // namespace

double shapeArea(const ShapeSpec& shape) {
  return std::visit(
      Overloaded{
          [](const SphereSpec& s) { return 4.0 * std::numbers::pi * s.radius * s.radius; },
          [](const QuadSpec& q) { return quadArea(q); },
          [](const DiskSpec& d) { return std::numbers::pi * d.radius * d.radius; },
          [](const BoxSpec& b) { return boxArea(b); },
          [](const MeshSpec& m) { return meshArea(m); },
      },
      shape.geometry);
}

int minLevel(const ShapeSpec& shape) {
  return std::holds_alternative<MeshSpec>(shape.geometry) ? 0 : 1;
}

Index triangleCount(const ShapeSpec& shape, int level) {
  return std::visit(Overloaded{
                        [&](const SphereSpec&) { return icosphereTriangles(level); },
                        [&](const QuadSpec& q) {
                          const QuadGrid g = quadGrid(q, level);
                          return 2 * Index{g.u} * g.v;
                        },
                        [&](const DiskSpec&) { return diskTriangles(level); },
                        [&](const BoxSpec& b) { return boxTriangles(b, boxGrid(b, level)); },
                        [&](const MeshSpec& m) { return meshTriangles(m, level); },
                    },
                    shape.geometry);
}

std::string levelDetail(const ShapeSpec& shape, int level) {
  return std::visit(Overloaded{
                        [&](const SphereSpec& s) {
                          return fmt::format("icosphere f={}{}", level, s.inward ? ", inward" : "");
                        },
                        [&](const QuadSpec& q) {
                          const QuadGrid g = quadGrid(q, level);
                          return fmt::format("grid {}x{}", g.u, g.v);
                        },
                        [&](const DiskSpec&) { return fmt::format("disk rings m={}", level); },
                        [&](const BoxSpec& b) {
                          const BoxGrid g = boxGrid(b, level);
                          return fmt::format("box grid {}x{}x{}{}{}", g[0], g[1], g[2],
                                             b.inward ? ", inward" : "", openFaces(b));
                        },
                        [&](const MeshSpec& m) {
                          return fmt::format("mesh '{}' s={} (F0={})", m.file.filename().string(),
                                             level, m.faces.rows());
                        },
                    },
                    shape.geometry);
}

SceneMesh buildShape(const ShapeSpec& shape, int level) {
  return std::visit(Overloaded{
                        [&](const SphereSpec& s) { return makeIcosphere(s, level); },
                        [&](const QuadSpec& q) { return makeQuadGrid(q, quadGrid(q, level)); },
                        [&](const DiskSpec& d) { return makeDisk(d, level); },
                        [&](const BoxSpec& b) { return makeBoxGrid(b, boxGrid(b, level)); },
                        [&](const MeshSpec& m) { return refineMesh(m, level); },
                    },
                    shape.geometry);
}

std::vector<int> chooseLevels(const std::vector<ShapeSpec>& shapes, Index n) {
  const std::size_t count = shapes.size();
  // Each shape's share of n by area
  std::vector<double> weight(count), target(count);
  double totalArea = 0.0;
  for (std::size_t s = 0; s < count; ++s) totalArea += weight[s] = shapeArea(shapes[s]);
  for (std::size_t s = 0; s < count; ++s) {
    weight[s] /= totalArea;
    target[s] = weight[s] * static_cast<double>(n);
  }

  // Nearest level per shape
  std::vector<int> level(count);
  Index total = 0;
  for (std::size_t s = 0; s < count; ++s) {
    level[s] = nearestLevel(shapes[s], target[s]);
    total += triangleCount(shapes[s], level[s]);
  }

  // Shapes interchangeable at their current level: same type, about the same
  // area, same counts one level either side (scene A's four spheres)
  const auto sameSize = [&](std::size_t s, std::size_t t) {
    if (shapes[s].geometry.index() != shapes[t].geometry.index() || level[s] != level[t]) {
      return false;
    }
    if (std::abs(weight[s] - weight[t]) > kSimilarAreaRelative * std::max(weight[s], weight[t])) {
      return false;
    }
    for (int l = std::max(minLevel(shapes[s]), level[s] - 1); l <= level[s] + 1; ++l) {
      if (triangleCount(shapes[s], l) != triangleCount(shapes[t], l)) return false;
    }
    return true;
  };
  const auto cost = [&](std::size_t s, int l) {
    const double ratio = std::log(static_cast<double>(triangleCount(shapes[s], l)) / target[s]);
    return weight[s] * ratio * ratio;
  };
  const auto miss = [n](Index t) { return std::abs(t - n); };

  // Steps towards n at the least distortion per triangle: first moving
  // interchangeable shapes together, then, if that cannot get close, alone
  for (const bool together : {true, false}) {
    while (static_cast<double>(miss(total)) > kAllocationTolerance * static_cast<double>(n)) {
      const int direction = total < n ? 1 : -1;
      std::vector<std::size_t> best;
      double bestCost = std::numeric_limits<double>::infinity();
      Index bestTotal = total;
      for (std::size_t s = 0; s < count; ++s) {
        const int next = level[s] + direction;
        if (next < minLevel(shapes[s])) continue;
        // The move: s with the shapes interchangeable with it
        std::vector<std::size_t> group{s};
        for (std::size_t t = 0; together && t < count; ++t) {
          if (t != s && sameSize(s, t)) group.push_back(t);
        }
        if (group.size() > 1 && group[1] < s) continue;  // the group was tried from its first
        Index delta = 0;
        double costChange = 0.0;
        for (const std::size_t t : group) {
          delta += triangleCount(shapes[t], next) - triangleCount(shapes[t], level[t]);
          costChange += cost(t, next) - cost(t, level[t]);
        }
        if (delta == 0 || miss(total + delta) >= miss(total)) continue;
        const double perTriangle = costChange / static_cast<double>(std::abs(delta));
        if (perTriangle < bestCost) {
          best = group;
          bestCost = perTriangle;
          bestTotal = total + delta;
        }
      }
      if (best.empty()) break;  // no move gets closer
      for (const std::size_t t : best) level[t] += direction;
      total = bestTotal;
    }
  }
  return level;
}

}  // namespace radfmm
