// The linear-time convexity proof of closed meshes
// (visibility/closed_convexity.hpp) and its use by shapeGeometries: every
// answer against the definition it proves, a scan of every vertex against
// every triangle's plane (O(T^2), small meshes); the meshes that look
// convex edge by edge but are not (a dent, two spheres in one shape, a
// bipyramid over a pentagram) must stay unproved; open and rotated shapes
// keep the scan's answers.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <vector>

#include "visibility/closed_convexity.hpp"
#include "visibility/shape_geometry.hpp"
#include "scene_fields.hpp"

namespace radfmm {
namespace {

// Triangles as shape_geometry keeps them: 3 vertices each, unit normals
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;

  void add(const Vec3& a, const Vec3& b, const Vec3& c) {
    vertices.insert(vertices.end(), {a, b, c});
    normals.push_back((b - a).cross(c - a).normalized());
  }
  void append(const Mesh& other) {
    for (std::size_t f = 0; f < other.normals.size(); ++f) {
      add(other.vertices[3 * f], other.vertices[3 * f + 1], other.vertices[3 * f + 2]);
    }
  }
  Mesh flipped() const {
    Mesh m;
    for (std::size_t f = 0; f < normals.size(); ++f) m.add(vertices[3 * f], vertices[3 * f + 2], vertices[3 * f + 1]);
    return m;
  }
};

// A subdivided octahedron projected onto a sphere, outward: each lattice
// point made once (keyed by its integer coordinates), so that shared
// vertices are bit-identical as a generator's are. `move` may displace points.
Mesh sphere(const Vec3& centre, double radius, int f, bool upperOnly = false,
            const std::function<Vec3(const std::array<int, 3>&, const Vec3&)>& move = {}) {
  Mesh m;
  std::map<std::array<int, 3>, Vec3> point;
  const auto at = [&](const std::array<int, 3>& key) {
    auto it = point.find(key);
    if (it == point.end()) {
      Vec3 p = centre + radius * Vec3(key[0], key[1], key[2]).normalized();
      if (move) p = move(key, p);
      it = point.emplace(key, p).first;
    }
    return it->second;
  };
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      for (int sz : {-1, 1}) {
        if (upperOnly && sz < 0) continue;
        std::array<std::array<int, 3>, 3> corner = {{{sx, 0, 0}, {0, sy, 0}, {0, 0, sz}}};
        if (sx * sy * sz < 0) std::swap(corner[1], corner[2]);  // outward
        const auto lattice = [&](int i, int j) {
          std::array<int, 3> key{};
          for (int d = 0; d < 3; ++d) key[d] = (f - i - j) * corner[0][d] + i * corner[1][d] + j * corner[2][d];
          return at(key);
        };
        for (int j = 0; j < f; ++j) {
          for (int i = 0; i + j < f; ++i) {
            m.add(lattice(i, j), lattice(i + 1, j), lattice(i, j + 1));
            if (i + j + 2 <= f) m.add(lattice(i + 1, j), lattice(i + 1, j + 1), lattice(i, j + 1));
          }
        }
      }
    }
  }
  return m;
}

// An axis-aligned box [lo, hi] with an n x n grid on each face, outward
// (each face's points made once: shared bit for bit). `rotate` turns it.
Mesh box(const Vec3& lo, const Vec3& hi, int n, const Eigen::Matrix3d& rotate = Eigen::Matrix3d::Identity()) {
  Mesh m;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side : {0, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto p = [&](int i, int j) {
        Vec3 x;
        x[axis] = side ? hi[axis] : lo[axis];
        // lo + (hi - lo) may not be hi: the edges' points as every face has them
        const auto grid = [&](int d, int k) { return k == n ? hi[d] : lo[d] + (hi[d] - lo[d]) * k / n; };
        x[u] = grid(u, i);
        x[v] = grid(v, j);
        return Vec3(rotate * x);
      };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis
          if (side) {
            m.add(p(i, j), p(i + 1, j), p(i + 1, j + 1));
            m.add(p(i, j), p(i + 1, j + 1), p(i, j + 1));
          } else {
            m.add(p(i, j), p(i + 1, j + 1), p(i + 1, j));
            m.add(p(i, j), p(i, j + 1), p(i + 1, j + 1));
          }
        }
      }
    }
  }
  return m;
}

// A bipyramid over a pentagram: equator points at 144 degree steps, so that
// the equator winds twice around the axis. Every edge is convex (each
// opposite vertex behind the neighbouring plane), yet each apex's star
// covers its disc twice and the surface cuts itself: not convex.
Mesh pentagramBipyramid() {
  Mesh m;
  const Vec3 top(0, 0, 1), bottom(0, 0, -1);
  std::array<Vec3, 5> e;
  for (int j = 0; j < 5; ++j) {
    const double t = 2.0 * std::numbers::pi * 2.0 * j / 5.0;
    e[static_cast<std::size_t>(j)] = Vec3(std::cos(t), std::sin(t), 0.0);
  }
  for (int j = 0; j < 5; ++j) {
    const Vec3& a = e[static_cast<std::size_t>(j)];
    const Vec3& b = e[static_cast<std::size_t>((j + 1) % 5)];
    m.add(top, a, b);
    m.add(bottom, b, a);
  }
  return m;
}

// The definition proved: every vertex behind (sign -1: in front) every
// triangle's plane within kShapeTolerance, by a scan
bool scanConvex(const Mesh& m, double sign) {
  for (std::size_t f = 0; f < m.normals.size(); ++f) {
    const double b = m.normals[f].dot(m.vertices[3 * f]);
    for (const Vec3& x : m.vertices) {
      if (sign * (m.normals[f].dot(x) - b) > kShapeTolerance) return false;
    }
  }
  return true;
}

ClosedConvexity prove(const Mesh& m) {
  return closedConvexity(m.vertices, weldTriangles(m.vertices), m.normals, kShapeTolerance);
}

// The mesh as one shape's patches, for shapeGeometries
Patches asPatches(const Mesh& m) {
  const Index n = static_cast<Index>(m.normals.size());
  Eigen::Matrix<double, Eigen::Dynamic, 9> v(n, 9);
  for (Index i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) v.row(i).segment<3>(3 * c) = m.vertices[static_cast<std::size_t>(3 * i + c)].transpose();
  }
  return makePatches(v, RgbField::Constant(n, 3, 0.5), RgbField::Zero(n, 3),
                     std::vector<int>(static_cast<std::size_t>(n), 0), {"mesh"});
}

TEST(ClosedConvexity, ProvesSpheresAndAxisAlignedBoxesFromBothSides) {
  for (const Mesh& m : {sphere(Vec3(0.1, -0.2, 0.3), 0.7, 6), box(Vec3(-0.5, -0.3, -0.2), Vec3(0.4, 0.6, 0.25), 4)}) {
    ASSERT_TRUE(scanConvex(m, 1.0));
    EXPECT_EQ(prove(m), ClosedConvexity::Outward);
    const Mesh in = m.flipped();
    ASSERT_TRUE(scanConvex(in, -1.0));
    EXPECT_EQ(prove(in), ClosedConvexity::Inward);
  }
}

TEST(ClosedConvexity, LeavesEveryNonConvexMeshUnproved) {
  // A dent: one point pushed a fifth of the radius in (its edges concave)
  const Mesh dented = sphere(Vec3::Zero(), 1.0, 6, false, [](const std::array<int, 3>& key, const Vec3& p) {
    return key == std::array<int, 3>{2, 2, 2} ? Vec3(0.8 * p) : p;
  });
  // Two spheres as one shape, each convex, apart (connectivity)
  Mesh two = sphere(Vec3(-1.5, 0, 0), 1.0, 4);
  two.append(sphere(Vec3(1.5, 0, 0), 1.0, 4));
  // Two spheres as one shape, overlapping (the union of their triangles cuts itself)
  Mesh glued = sphere(Vec3(-0.5, 0, 0), 1.0, 4);
  glued.append(sphere(Vec3(0.5, 0, 0), 1.0, 4));
  const Mesh star = pentagramBipyramid();
  for (const Mesh* m : std::vector<const Mesh*>{&dented, &two, &glued, &star}) {
    ASSERT_FALSE(scanConvex(*m, 1.0));
    ASSERT_FALSE(scanConvex(*m, -1.0));
    EXPECT_EQ(prove(*m), ClosedConvexity::Unproved);
    EXPECT_EQ(prove(m->flipped()), ClosedConvexity::Unproved);
  }
  // The bipyramid is convex at every edge (the opposite vertex of each
  // triangle sharing an edge with f lies behind f's plane, by far more than
  // rounding): only the stars' winding (closed_convexity.hpp, (c)) refuses it
  Index edges = 0;
  for (std::size_t f = 0; f < star.normals.size(); ++f) {
    for (std::size_t g = 0; g < star.normals.size(); ++g) {
      int shared = 0;
      Vec3 other = Vec3::Zero();
      for (int a = 0; a < 3; ++a) {
        bool in = false;
        for (int b = 0; b < 3; ++b) in = in || star.vertices[3 * g + a] == star.vertices[3 * f + b];
        if (in) {
          ++shared;
        } else {
          other = star.vertices[3 * g + a];
        }
      }
      if (g == f || shared != 2) continue;
      ++edges;
      EXPECT_LT(star.normals[f].dot(other - star.vertices[3 * f]), -0.1) << f << " " << g;
    }
  }
  EXPECT_EQ(edges, 2 * 15);
}

TEST(ClosedConvexity, ShapeGeometriesGiveTheScansAnswersOpenOrClosed) {
  // Open (a hemisphere: convex from outside by the scan, no closed proof),
  // rotated (flat creases rounded), non-convex and convex ones
  const Eigen::Matrix3d rotate = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  Mesh two = sphere(Vec3(-1.5, 0, 0), 1.0, 3);
  two.append(sphere(Vec3(1.5, 0, 0), 1.0, 3));
  const std::vector<Mesh> meshes = {sphere(Vec3::Zero(), 1.0, 5, true),
                                    box(Vec3(-1, -1, -1), Vec3(1, 0.5, 0.2), 3, rotate),
                                    box(Vec3(-1, -1, -1), Vec3(1, 0.5, 0.2), 3, rotate).flipped(),
                                    sphere(Vec3::Zero(), 1.0, 5),
                                    sphere(Vec3::Zero(), 1.0, 5).flipped(),
                                    pentagramBipyramid(),
                                    two};
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    SCOPED_TRACE(k);
    const Patches p = asPatches(meshes[k]);
    // shapeGeometries works in the kernel frame: scan the same vertices there
    const ShapeGeometry g = shapeGeometries(p, 1)[0];
    Mesh framed;
    for (std::size_t f = 0; f < g.normals.size(); ++f) {
      framed.vertices.insert(framed.vertices.end(), {g.vertices[3 * f], g.vertices[3 * f + 1], g.vertices[3 * f + 2]});
      framed.normals.push_back(g.normals[f]);
    }
    EXPECT_EQ(g.convexOutward, scanConvex(framed, 1.0));
    EXPECT_EQ(g.convexInward, scanConvex(framed, -1.0));
  }
  // The hemisphere and the rotated box are convex by the scan, not by the closed proof
  EXPECT_EQ(prove(meshes[0]), ClosedConvexity::Unproved);
  EXPECT_TRUE(shapeGeometries(asPatches(meshes[0]), 1)[0].convexOutward);
  EXPECT_TRUE(shapeGeometries(asPatches(meshes[1]), 1)[0].convexOutward);
  EXPECT_TRUE(shapeGeometries(asPatches(meshes[2]), 1)[0].convexInward);
}

TEST(ClosedConvexity, ProvesSceneASpheresInTheKernelFrame) {
  // The speed-up itself: the spheres of scene A, as shapeGeometries holds
  // them (kernel frame, the patches' stored normals), are proved by the
  // closed proof, not left to the scan (which gives the same answer, only
  // in O(T sqrt T)). A proof that stopped firing there would pass every
  // other test.
  const Patches& p = testing::cachedScene("a.json", 3000).patches;
  int shapes = 0;
  for (int s : p.shape) shapes = std::max(shapes, s + 1);
  ASSERT_EQ(shapes, 5);
  const std::vector<ShapeGeometry> g = shapeGeometries(p, shapes);
  for (int s = 0; s < shapes; ++s) {
    SCOPED_TRACE(s);
    const ShapeGeometry& shape = g[static_cast<std::size_t>(s)];
    EXPECT_EQ(closedConvexity(shape.vertices, weldTriangles(shape.vertices), shape.normals, kShapeTolerance),
              ClosedConvexity::Outward);
    EXPECT_TRUE(shape.convexOutward);
  }
}

// m with every vertex moved by `move` (all copies of a point alike, so
// that welding still holds), normals recomputed
Mesh moved(const Mesh& m, const std::function<Vec3(const Vec3&)>& move) {
  Mesh out;
  for (std::size_t f = 0; f < m.normals.size(); ++f) {
    out.add(move(m.vertices[3 * f]), move(m.vertices[3 * f + 1]), move(m.vertices[3 * f + 2]));
  }
  return out;
}

// An outward tetrahedron with its apex at `apex`, base below it
Mesh tetrahedron(const Vec3& apex, double size) {
  Mesh m;
  const Vec3 a = apex + size * Vec3(1, 0, -1), b = apex + size * Vec3(-0.5, 0.866, -1),
             c = apex + size * Vec3(-0.5, -0.866, -1);
  m.add(a, c, b);  // base, facing down
  m.add(apex, a, b);
  m.add(apex, b, c);
  m.add(apex, c, a);
  return m;
}

TEST(ClosedConvexity, EdgeCasesStayUnprovedOrProvedAsTheScanSays) {
  // From a review of the proof (session 10): meshes at the edges of its
  // steps. Each non-convex one must be Unproved (the scan decides), each
  // convex one proved, whatever its scale.
  // Two tetrahedra sharing only a vertex: every star but one is fine, the
  // shared vertex's triangles form two cycles (not a 2-manifold)
  Mesh touching = tetrahedron(Vec3::Zero(), 1.0);
  touching.append(moved(tetrahedron(Vec3::Zero(), 1.0), [](const Vec3& v) { return Vec3(v.x(), v.y(), -v.z()); }).flipped());
  // A tetrahedron with one face also present reversed (an edge of 3 triangles)
  Mesh doubled = tetrahedron(Vec3::Zero(), 1.0);
  const Vec3 a = doubled.vertices[0], b = doubled.vertices[1], c = doubled.vertices[2];  // copies: add grows the vector
  doubled.add(a, c, b);
  // A box whose top face folds in along x = 0 (a valley with axis-aligned
  // edges: the concave sign is exact, no rounding involved)
  const Mesh folded = moved(box(Vec3(-1, -1, -1), Vec3(1, 1, 1), 4), [](const Vec3& v) {
    return v.z() == 1.0 && v.x() == 0.0 ? Vec3(v.x(), v.y(), 0.8) : v;
  });
  for (const Mesh* m : std::vector<const Mesh*>{&touching, &doubled, &folded}) {
    ASSERT_FALSE(scanConvex(*m, 1.0));
    EXPECT_EQ(prove(*m), ClosedConvexity::Unproved);
    EXPECT_EQ(prove(m->flipped()), ClosedConvexity::Unproved);
  }
  // A sphere with one copy of one point 1 ulp off: the copies no longer
  // weld, so the mesh has a border and is Unproved, while the scan still
  // finds it convex (1 ulp is far inside its tolerance): shapeGeometries
  // gives the scan's answer
  Mesh ulp = sphere(Vec3::Zero(), 1.0, 4);
  ulp.vertices[5].x() = std::nextafter(ulp.vertices[5].x(), 2.0);
  ASSERT_TRUE(scanConvex(ulp, 1.0));
  EXPECT_EQ(prove(ulp), ClosedConvexity::Unproved);
  EXPECT_TRUE(shapeGeometries(asPatches(ulp), 1)[0].convexOutward);
  // Scaled spheres. The exact signs and the star's direction are
  // scale-free, the caller's tolerance is not (absolute, kernel frame:
  // the normals' disagreement times the diameter must stay below it). So a
  // sphere of 1e-6 is proved; one of 1e6 is Unproved against
  // kShapeTolerance (8e-11 x its diameter 1.4e6 is above 1e-9) and
  // proved against a tolerance scaled with it. shapeGeometries hands the
  // proof kernel-frame shapes, diameters of a few units.
  const auto closed = [](const Mesh& m, double tolerance) {
    return closedConvexity(m.vertices, weldTriangles(m.vertices), m.normals, tolerance);
  };
  const Mesh tiny = sphere(Vec3(0.1, -0.2, 0.3) * 1e-6, 0.7e-6, 5);
  EXPECT_EQ(closed(tiny, kShapeTolerance), ClosedConvexity::Outward);
  EXPECT_EQ(closed(tiny.flipped(), kShapeTolerance), ClosedConvexity::Inward);
  const Mesh huge = sphere(Vec3(0.1, -0.2, 0.3) * 1e6, 0.7e6, 5);
  EXPECT_EQ(closed(huge, kShapeTolerance), ClosedConvexity::Unproved);
  EXPECT_EQ(closed(huge, 1e6 * kShapeTolerance), ClosedConvexity::Outward);
  EXPECT_EQ(closed(huge.flipped(), 1e6 * kShapeTolerance), ClosedConvexity::Inward);
}

}  // namespace
}  // namespace radfmm
