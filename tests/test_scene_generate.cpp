// Scene generation (scene/generate.hpp and the generators under src/scene):
// N is reached, normals face the front, output is reproducible, areas match
// the analytic surfaces, and scene A needs no visibility term.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "scene/disk.hpp"
#include "scene/generate.hpp"
#include "scene/grid.hpp"
#include "scene/icosphere.hpp"
#include "scene/resolution.hpp"
#include "scene/scene_file.hpp"

namespace radfmm {
namespace {

const std::string kScenesDir = std::string(RADFMM_SOURCE_DIR) + "/scenes/";

// The generation rule: N reached within 10% of the request.
constexpr double kNTolerance = 0.10;

SceneDescription sceneFromShapes(const std::string& shapes) {
  return parseScene(R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + shapes + "]}",
                    "test.json", ".");
}

double meshArea(const SceneMesh& mesh) {
  double area = 0.0;
  for (const auto face : mesh.faces()) {
    std::vector<Vec3> v;
    for (const auto fv : face.vertices()) v.push_back(toVec3(mesh.point(fv)));
    area += 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).norm();
  }
  return area;
}

TEST(SceneGenerate, ReachesNWithinTenPercent) {
  for (const char* name : {"a.json", "b.json"}) {
    const SceneDescription scene = loadScene(kScenesDir + name);
    for (const Index n : {Index{1000}, Index{5000}, Index{20000}}) {
      const GeneratedScene g = generateScene(scene, n);
      EXPECT_EQ(g.requested, n);
      EXPECT_EQ(g.patches.size(), g.reached);
      EXPECT_EQ(g.meshFaces.rows(), g.reached);
      EXPECT_LE(std::abs(static_cast<double>(g.reached - n)), kNTolerance * static_cast<double>(n))
          << name << ": reached " << g.reached << " for n = " << n;
      ASSERT_FALSE(g.messages.empty());
      EXPECT_EQ(g.messages[0].rfind("N reached ", 0), 0u) << g.messages[0];
      Index sum = 0;
      for (const ShapeReport& r : g.shapes) sum += r.reached;
      EXPECT_EQ(sum, g.reached);
    }
  }
}

TEST(SceneGenerate, SceneASpheresShareOneResolution) {
  // Scene A is symmetric under quarter turns about z; its four equal spheres
  // move together in the allocation, so its mesh is symmetric too
  const SceneDescription scene = loadScene(kScenesDir + "a.json");
  for (const Index n : {Index{1000}, Index{5000}, Index{20000}}) {
    const GeneratedScene g = generateScene(scene, n);
    for (int s = 1; s < 4; ++s) EXPECT_EQ(g.shapes[s].reached, g.shapes[0].reached) << "n = " << n;
  }
}

TEST(SceneGenerate, FarFromNIsReported) {
  // One sphere has at least 20 triangles; n = 5 cannot be met
  const GeneratedScene g = generateScene(
      sceneFromShapes(
          R"({"type": "sphere", "center": [0,0,0], "radius": 1, "reflectance": [0.5,0.5,0.5]})"),
      5);
  EXPECT_EQ(g.reached, 20);
  ASSERT_EQ(g.messages.size(), 2u);
  EXPECT_NE(g.messages[1].find("outside 10%: nearest achievable N is 20"), std::string::npos)
      << g.messages[1];
  EXPECT_EQ(withThousands(19840), "19,840");
  EXPECT_EQ(withThousands(-1234567), "-1,234,567");
}

TEST(SceneGenerate, SphereNormalsFaceOutwardOrInward) {
  const SceneDescription a = loadScene(kScenesDir + "a.json");
  const GeneratedScene g = generateScene(a, 5000);
  for (Index i = 0; i < g.patches.size(); ++i) {
    const auto& sphere = std::get<SphereSpec>(a.shapes[g.patches.shape[i]].geometry);
    const Vec3 out = g.patches.centre.row(i).transpose() - sphere.center;
    // A flat triangle's normal is within a few degrees of the radial direction
    EXPECT_GT(g.patches.normal.row(i).dot(out.normalized().transpose()), 0.9) << "patch " << i;
  }
  const GeneratedScene room = generateScene(
      sceneFromShapes(R"({"type": "sphere", "center": [1,2,3], "radius": 2, "inward": true,
                          "reflectance": [0.5,0.5,0.5]})"),
      2000);
  for (Index i = 0; i < room.patches.size(); ++i) {
    const Vec3 out = room.patches.centre.row(i).transpose() - Vec3(1, 2, 3);
    EXPECT_LT(room.patches.normal.row(i).dot(out.transpose()), 0.0) << "patch " << i;
  }
}

TEST(SceneGenerate, CornellNormalsPointIntoTheRoom) {
  const Vec3 roomCentre(278, 274, 280);
  const SceneDescription b = loadScene(kScenesDir + "b.json");
  for (const Index n : {Index{1000}, Index{20000}}) {
    const GeneratedScene g = generateScene(b, n);
    for (Index i = 0; i < g.patches.size(); ++i) {
      const Vec3 in = roomCentre - g.patches.centre.row(i).transpose();
      EXPECT_GT(g.patches.normal.row(i).dot(in.transpose()), 0.0)
          << g.shapeNames[g.patches.shape[i]] << " patch " << i;
    }
  }
  // The light faces straight down
  const GeneratedScene g = generateScene(b, 1000);
  for (Index i = 0; i < g.patches.size(); ++i) {
    if (g.shapeNames[g.patches.shape[i]] == "light") {
      EXPECT_NEAR(g.patches.normal(i, 1), -1.0, 1e-12);
      EXPECT_GT(g.patches.emission(i, 0), 0.0);
    }
  }
}

TEST(SceneGenerate, BoxNormalsAndSharedEdges) {
  const Vec3 centre(0.5, 1.0, 1.5);
  // Outward, inward, and through a mirroring transform (x -> -x), which must
  // keep "outward" outward
  const struct {
    std::string json;
    double sign;
    Vec3 centre;
  } cases[] = {
      {R"({"type": "box", "min": [0,0,0], "max": [1,2,3], "reflectance": [0.5,0.5,0.5]})", -1.0,
       centre},
      {R"({"type": "box", "min": [0,0,0], "max": [1,2,3], "inward": true, "reflectance": [0.5,0.5,0.5]})",
       1.0, centre},
      {R"({"type": "box", "transform": [[-1,0,0,0],[0,2,0,0],[0,0,3,0]], "reflectance": [0.5,0.5,0.5]})",
       -1.0, Vec3(-0.5, 1.0, 1.5)},
  };
  for (const auto& c : cases) {
    const SceneDescription scene = sceneFromShapes(c.json);
    const GeneratedScene g = generateScene(scene, 3000);
    for (Index i = 0; i < g.patches.size(); ++i) {
      const Vec3 in = c.centre - g.patches.centre.row(i).transpose();
      EXPECT_GT(c.sign * g.patches.normal.row(i).dot(in.transpose()), 0.0)
          << c.json << " patch " << i;
    }
    // Closed surface with shared edges: Euler V - E + F = 2 with E = 3F/2
    EXPECT_EQ(g.meshVertices.rows(), g.reached / 2 + 2) << c.json;
    // Planar faces: the grid area is exact up to rounding
    EXPECT_NEAR(g.patches.area.sum(), 2 * (1 * 2 + 2 * 3 + 3 * 1), 1e-12 * 22) << c.json;
  }
  // An open face is left out
  const GeneratedScene open = generateScene(
      sceneFromShapes(
          R"({"type": "box", "min": [0,0,0], "max": [1,1,1], "inward": true, "open": ["-z"],
                          "reflectance": [0.5,0.5,0.5]})"),
      500);
  for (Index i = 0; i < open.patches.size(); ++i) EXPECT_GT(open.patches.centre(i, 2), 0.0);
  EXPECT_NEAR(open.patches.area.sum(), 5.0, 1e-12 * 5);
}

TEST(SceneGenerate, IdenticalInputGivesIdenticalOutput) {
  for (const char* name : {"a.json", "b.json"}) {
    const GeneratedScene first = generateScene(loadScene(kScenesDir + name), 5000);
    const GeneratedScene second = generateScene(loadScene(kScenesDir + name), 5000);
    // Exact comparison: the same operations in the same order
    EXPECT_TRUE(first.patches.vertices == second.patches.vertices) << name;
    EXPECT_TRUE(first.meshVertices == second.meshVertices) << name;
    EXPECT_TRUE(first.meshFaces == second.meshFaces) << name;
    EXPECT_EQ(first.patches.shape, second.patches.shape) << name;
  }
}

TEST(SceneGenerate, SceneAHasNoOcclusion) {
  // Sufficient: the convex hull of spheres a and b lies within distance
  // max(r_a, r_b) of the segment joining their centres, so a third sphere
  // whose centre is farther than r_c + max(r_a, r_b) from it blocks no line
  // between points of a and b.
  const SceneDescription a = loadScene(kScenesDir + "a.json");
  ASSERT_EQ(a.shapes.size(), 5u);
  std::vector<SphereSpec> spheres;
  for (const ShapeSpec& s : a.shapes) spheres.push_back(std::get<SphereSpec>(s.geometry));
  const auto distanceToSegment = [](const Vec3& p, const Vec3& a, const Vec3& b) {
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    return (p - (a + t * (b - a))).norm();
  };
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    for (std::size_t j = i + 1; j < spheres.size(); ++j) {
      for (std::size_t k = 0; k < spheres.size(); ++k) {
        if (k == i || k == j) continue;
        const double d = distanceToSegment(spheres[k].center, spheres[i].center, spheres[j].center);
        EXPECT_GT(d, spheres[k].radius + std::max(spheres[i].radius, spheres[j].radius))
            << a.shapes[k].name << " may hide " << a.shapes[i].name << " from " << a.shapes[j].name;
      }
    }
  }
  // The light has no reflectance to speak of; the others do not emit
  EXPECT_LT(a.shapes[4].reflectance.maxCoeff(), 0.1);
  EXPECT_GT(a.shapes[4].emission.minCoeff(), 0.0);
  for (int s = 0; s < 4; ++s) EXPECT_EQ(a.shapes[s].emission, Vec3::Zero());
}

TEST(SceneGenerate, IcosphereAreaConvergesFromBelow) {
  // The geodesic polyhedron is inscribed in the sphere, so its area is below
  // 4 pi r^2; its chords differ from arcs at second order in the edge length
  // (~1/f), and the measured relative error times f^2 rises from 0.238 (f=1)
  // towards 0.308: bound 0.31 / f^2. Radii 1e-8 and 1e8 check the scale.
  for (const double radius : {1.0, 1e-8, 1e8}) {
    double previous = 1.0;
    for (const int f : {1, 2, 3, 5, 8, 13, 21}) {
      SphereSpec sphere;
      sphere.radius = radius;
      sphere.center = Vec3(3, -1, 2) * radius;
      const SceneMesh mesh = makeIcosphere(sphere, f);
      ASSERT_EQ(static_cast<Index>(mesh.n_faces()), icosphereTriangles(f));
      // Closed, with shared vertices: V = F/2 + 2
      EXPECT_EQ(static_cast<Index>(mesh.n_vertices()), 10 * f * f + 2);
      const double exact = 4.0 * std::numbers::pi * radius * radius;
      const double error = 1.0 - meshArea(mesh) / exact;
      EXPECT_GT(error, 0.0) << "f = " << f;
      EXPECT_LT(error, previous) << "f = " << f;
      EXPECT_LT(error, 0.31 / (f * f)) << "f = " << f;
      previous = error;
    }
  }
}

TEST(SceneGenerate, QuadGridAreaIsExact) {
  // Planar quads (the Cornell floor is a trapezoid): the cells tile it, so the
  // area matches to rounding at every resolution
  const SceneDescription b = loadScene(kScenesDir + "b.json");
  const QuadSpec& floor = std::get<QuadSpec>(b.shapes[0].geometry);
  const double exact = 0.5 * (552.8 + 549.6) * 559.2;
  for (const int level : {1, 2, 7, 30}) {
    const QuadGrid grid = quadGrid(floor, level);
    const SceneMesh mesh = makeQuadGrid(floor, grid);
    EXPECT_EQ(static_cast<Index>(mesh.n_faces()), 2 * grid.u * grid.v);
    EXPECT_NEAR(meshArea(mesh), exact, 1e-12 * exact) << "level " << level;
  }
  // Near-square cells: u:v follows the side lengths of the 130 x 105 light
  const QuadGrid light = quadGrid(std::get<QuadSpec>(b.shapes[5].geometry), 12);
  EXPECT_EQ(light.u, 10);  // round(12 * 105 / 130) along c0->c1 (105 mm)
  EXPECT_EQ(light.v, 12);
}

TEST(SceneGenerate, DiskAreaAndNormals) {
  // The rings tile the inscribed 6m-gon: area 3 m R^2 sin(2 pi / 6m) exactly
  DiskSpec disk;
  disk.center = Vec3(1, 2, 3);
  disk.normal = Vec3(1, -2, 0.5).normalized();
  disk.radius = 2.5;
  for (const int m : {1, 2, 3, 10}) {
    const SceneMesh mesh = makeDisk(disk, m);
    ASSERT_EQ(static_cast<Index>(mesh.n_faces()), diskTriangles(m));
    const double polygon =
        3.0 * m * disk.radius * disk.radius * std::sin(2.0 * std::numbers::pi / (6 * m));
    EXPECT_NEAR(meshArea(mesh), polygon, 1e-12 * polygon) << "m = " << m;
    for (const auto face : mesh.faces()) {
      std::vector<Vec3> v;
      for (const auto fv : face.vertices()) v.push_back(toVec3(mesh.point(fv)));
      const Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]).normalized();
      EXPECT_NEAR(n.dot(disk.normal), 1.0, 1e-9) << "m = " << m;
    }
  }
}

TEST(SceneGenerate, PatchesCarryTheirShapesColours) {
  const GeneratedScene g = generateScene(loadScene(kScenesDir + "b.json"), 1000);
  const SceneDescription b = loadScene(kScenesDir + "b.json");
  for (Index i = 0; i < g.patches.size(); ++i) {
    const ShapeSpec& s = b.shapes[g.patches.shape[i]];
    EXPECT_EQ(g.patches.rho.row(i), s.reflectance.transpose());
    EXPECT_EQ(g.patches.emission.row(i), s.emission.transpose());
    // The indexed mesh is the same triangle as the patch
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(g.meshVertices.row(g.meshFaces(i, k)), g.patches.vertices.row(i).segment<3>(3 * k));
    }
  }
  // Display colour: reflectance, emitters their emission scaled to max 1
  const RgbField colour = displayColour(g.patches);
  for (Index i = 0; i < g.patches.size(); ++i) {
    const bool emits = g.patches.emission.row(i).maxCoeff() > 0.0;
    const Eigen::RowVector3d expected =
        emits ? Eigen::RowVector3d::Ones() : Eigen::RowVector3d(g.patches.rho.row(i));
    EXPECT_EQ(colour.row(i), expected) << "patch " << i;
  }
}

}  // namespace
}  // namespace radfmm
