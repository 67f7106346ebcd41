// Mesh shapes read from files (scene/mesh_file.hpp) and coloured meshes
// written for viewers (writeColouredMesh), through small files in a
// temporary folder that each test removes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "scene/generate.hpp"
#include "scene/mesh_file.hpp"
#include "scene/mesh_file_check.hpp"
#include "scene/resolution.hpp"
#include "scene/scene_file.hpp"
#include "scene/scene_mesh.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

// A unit square (one quad face) and a triangle sharing its right edge: two
// faces in the file, three triangles once the quad is split; area 1.5, all
// facing +z.
constexpr const char* kQuadObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
    "f 1 2 3 4\nf 2 5 3\n";
constexpr double kQuadObjArea = 1.5;

class SceneMeshFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test, so tests run in parallel do not share files
    dir_ = testing::freshTestDir("radfmm-test-scene-mesh");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // A scene file beside the mesh, naming it relative to its own folder.
  std::filesystem::path meshScene(const std::string& meshName,
                                  const std::string& extra = "") const {
    return write("scene.json", R"({"format": "radfmm-scene", "version": 1, "shapes": [
        {"type": "mesh", "name": "part", "file": ")" +
                                   meshName + R"(", "reflectance": [0.5, 0.5, 0.5])" + extra +
                                   "}]}");
  }

  std::filesystem::path dir_;
};

std::string inputErrorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError";
  return {};
}

TEST_F(SceneMeshFiles, LoadsTriangulatesAndRefines) {
  write("quad.obj", kQuadObj);
  const SceneDescription scene = loadScene(meshScene("quad.obj"));
  const auto& mesh = std::get<MeshSpec>(scene.shapes[0].geometry);
  EXPECT_EQ(mesh.fileFaces, 2);
  EXPECT_EQ(mesh.polygonsTriangulated, 1);
  ASSERT_EQ(mesh.faces.rows(), 3);

  for (int s = 0; s <= 3; ++s) {
    // 1-to-4 splits: 4^s F0 triangles on the same flat facets (area exact)
    EXPECT_EQ(triangleCount(scene.shapes[0], s), 3 << (2 * s));
    const SceneMesh refined = refineMesh(mesh, s);
    ASSERT_EQ(static_cast<Index>(refined.n_faces()), 3 << (2 * s));
    double area = 0.0;
    for (const auto face : refined.faces()) {
      std::vector<Vec3> v;
      for (const auto fv : face.vertices()) v.push_back(toVec3(refined.point(fv)));
      const Vec3 cross = (v[1] - v[0]).cross(v[2] - v[0]);
      EXPECT_GT(cross.z(), 0.0) << "s = " << s;  // winding kept
      area += 0.5 * cross.norm();
    }
    EXPECT_NEAR(area, kQuadObjArea, 1e-14) << "s = " << s;
  }

  // n = 48 is exactly s = 2; the notes say the file was triangulated
  const GeneratedScene g = generateScene(scene, 48);
  EXPECT_EQ(g.reached, 48);
  EXPECT_EQ(g.shapes[0].detail, "mesh 'quad.obj' s=2 (F0=3)");
  bool noted = false;
  for (const std::string& m : g.messages)
    noted = noted || m.find("triangulated 1 of the 2 faces") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST_F(SceneMeshFiles, TransformKeepsTheFront) {
  // Scale by 2 and mirror x: area x4, and the front must stay +z
  write("quad.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3\n3 1 4 2\n");
  const SceneDescription scene = loadScene(
      meshScene("quad.off", R"(, "transform": [[-2, 0, 0, 5], [0, 2, 0, 0], [0, 0, 2, 1]])"));
  const GeneratedScene g = generateScene(scene, 12);
  EXPECT_EQ(g.reached, 12);
  EXPECT_NEAR(g.patches.area.sum(), 4 * kQuadObjArea, 1e-12);
  for (Index i = 0; i < g.patches.size(); ++i) {
    EXPECT_NEAR(g.patches.normal(i, 2), 1.0, 1e-12) << "patch " << i;
    EXPECT_NEAR(g.patches.centre(i, 2), 1.0, 1e-12);
  }
}

TEST_F(SceneMeshFiles, UnreadableMeshIsAnInputError) {
  write("broken.off", "this is not an OFF file\n");
  const std::string message = inputErrorOf([&] { loadScene(meshScene("broken.off")); });
  EXPECT_NE(message.find("shapes[0].file: mesh file"), std::string::npos) << message;
  EXPECT_NE(message.find("broken.off': an OFF file starts with the keyword OFF"), std::string::npos)
      << message;

  const std::string missing = inputErrorOf([&] { loadScene(meshScene("absent.stl")); });
  EXPECT_NE(missing.find("absent.stl' does not exist"), std::string::npos) << missing;
}

// Every format and encoding OpenMesh writes passes the checks before reading
// (mesh_file_check.hpp) and loads whole: the checks refuse nothing valid.
TEST_F(SceneMeshFiles, EveryFormatOpenMeshWritesLoads) {
  write("quad.obj", kQuadObj);
  const MeshSpec source = readMeshFile(dir_ / "quad.obj", Affine3x4::Identity(), "test");
  const SceneMesh refined = refineMesh(source, 2);  // 48 triangles, 35 vertices
  for (const char* ext : {".obj", ".off", ".ply", ".stl"}) {
    for (const bool binary : {false, true}) {
      if (binary && std::string(ext) == ".obj") continue;  // OBJ is text only
      const std::filesystem::path file =
          dir_ / (std::string(binary ? "binary" : "ascii") + ext);
      OpenMesh::IO::Options options;
      if (binary) options += OpenMesh::IO::Options::Binary;
      ASSERT_TRUE(OpenMesh::IO::write_mesh(refined, file.string(), options)) << file;
      const MeshSpec back = readMeshFile(file, Affine3x4::Identity(), "test");
      EXPECT_EQ(back.faces.rows(), 48) << file;
      // Float coordinates in the files; the area is exact in float here
      EXPECT_NEAR(meshArea(back), kQuadObjArea, 1e-6) << file;
    }
  }
}

// OpenMesh's ASCII readers skip a vertex whose coordinate does not parse and
// shift every later index, so that faces silently take the wrong vertices:
// the checks refuse the file, naming the line.
TEST_F(SceneMeshFiles, UnparsableCoordinateIsRefusedNotSkipped) {
  // Face 1 3 4 would become (0,0,0), (1,1,0), (0,1,0) with vertex 2 skipped
  write("shift.obj", "v 0 0 0\nv 5 nan 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 3 4\n");
  const std::string message = inputErrorOf([&] { loadScene(meshScene("shift.obj")); });
  EXPECT_NE(message.find("shift.obj': line 2: coordinate 'nan' is not a finite decimal number"),
            std::string::npos)
      << message;
  for (const char* token : {"inf", "1e39", "0x10", "1.5e3x", "-", "1e", ".e1"}) {
    const std::string text = std::string("v 0 0 0\nv 1 0 0\nv ") + token + " 1 0\nf 1 2 3\n";
    const std::string m = inputErrorOf([&] { checkMeshFileBytes(text, "obj"); });
    EXPECT_NE(m.find(std::string("line 3: coordinate '") + token + "'"), std::string::npos) << m;
  }
  // Numbers a C++ stream reads as floats pass; underflow reads as zero
  EXPECT_EQ(checkMeshFileBytes("v +1 -2. .5e-3\nv 1e-50 3E+2 -0\nv 1 2 3\nf 1 2 3\n", "obj")
                .vertices,
            3);
}

// Triangles on the same three vertices cannot be refined (their children
// would put four faces on an edge); triangles that only share a vertex can.
TEST_F(SceneMeshFiles, TwoSidedTrianglesAreRefusedBowtiesRefine) {
  write("sheet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n");
  EXPECT_NE(inputErrorOf([&] { loadScene(meshScene("sheet.obj")); })
                .find("sheet.obj': triangles 0 and 1 have the same three vertices"),
            std::string::npos);
  write("bowtie.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nf 1 2 3\nf 1 4 5\n");
  const SceneDescription scene = loadScene(meshScene("bowtie.obj"));
  EXPECT_EQ(refineMesh(std::get<MeshSpec>(scene.shapes[0].geometry), 2).n_faces(), 32u);
}

TEST_F(SceneMeshFiles, CountsTheFileCannotHoldAreRefused) {
  // Refused before OpenMesh reserves them
  EXPECT_NE(inputErrorOf([&] { checkMeshFileBytes("OFF\n2000000000 1 0\n0 0 0\n", "off"); })
                .find("declares 2000000000 vertices and 1 faces, more than its 6 bytes can hold"),
            std::string::npos);
  EXPECT_NE(inputErrorOf([&] { checkMeshFileBytes("OFF\n99999999999 1 0\n", "off"); })
                .find("line 2: the vertex count '99999999999' is not a whole number"),
            std::string::npos);
  EXPECT_NE(inputErrorOf([&] {
              checkMeshFileBytes(
                  "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                  "property float x\nproperty float y\nproperty float z\nend_header\n",
                  "ply");
            }).find("more elements than the 0 bytes after it can hold"),
            std::string::npos);
  EXPECT_NE(inputErrorOf([&] { checkMeshFileBytes(std::string(83, 'x'), "stl"); })
                .find("neither ASCII STL"),
            std::string::npos);
}

TEST_F(SceneMeshFiles, DeclaredCountsOfValidFiles) {
  // OFF with colours and blank lines; OpenMesh reads no vertex after a
  // comment line (and says nothing), so one is refused
  const DeclaredMeshCounts off = checkMeshFileBytes(
      "COFF\n\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n\n0 1 0 0 0 255 255\n3 0 1 2\n",
      "off");
  EXPECT_EQ(off.vertices, 3);
  EXPECT_EQ(off.faces, 1);
  EXPECT_NE(inputErrorOf([&] { checkMeshFileBytes("OFF\n# c\n3 1 0\n0 0 0\n", "off"); })
                .find("line 2: OpenMesh's OFF reader takes no comment lines"),
            std::string::npos);
  EXPECT_NE(inputErrorOf([&] { checkMeshFileBytes("OFF 3 1 0\n0 0 0\n", "off"); })
                .find("line 1: OpenMesh's OFF reader wants the counts on the line after"),
            std::string::npos);
  // PLY with an extra vertex property before x and a comment
  const DeclaredMeshCounts ply = checkMeshFileBytes(
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty uchar flag\n"
      "property float x\nproperty float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n7 0 0 0\n7 1 0 0\n7 0 1 0\n"
      "3 0 1 2\n",
      "ply");
  EXPECT_EQ(ply.vertices, 3);
  EXPECT_EQ(ply.faces, 1);
  const DeclaredMeshCounts stl = checkMeshFileBytes(
      "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
      "   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n",
      "stl");
  EXPECT_FALSE(stl.vertices.has_value());  // the STL reader merges vertices
  EXPECT_EQ(stl.faces, 1);
}

TEST_F(SceneMeshFiles, ColouredMeshReadsBack) {
  const GeneratedScene g =
      generateScene(loadScene(std::string(RADFMM_SOURCE_DIR) + "/scenes/b.json"), 1000);
  const RgbField colour = displayColour(g.patches);
  const std::filesystem::path out = dir_ / "b.ply";
  writeColouredMesh(g, colour, out);
  // Only the target is left in the folder: no temporary of the atomic write.
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }

  SceneMesh back;
  back.request_face_colors();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::FaceColor;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(back, out.string(), options));
  EXPECT_TRUE(options.face_has_color());
  ASSERT_EQ(static_cast<Index>(back.n_faces()), g.reached);
  for (Index i = 0; i < g.reached; ++i) {
    const auto c = back.color(OpenMesh::FaceHandle(static_cast<int>(i)));
    for (int k = 0; k < 3; ++k) {
      // 8-bit channels: the nearest of 256 levels
      EXPECT_EQ(static_cast<int>(c[k]), static_cast<int>(std::lround(colour(i, k) * 255.0)))
          << "face " << i;
    }
  }
}

TEST_F(SceneMeshFiles, ColouredMeshClampsAndRefusesBadTargets) {
  const GeneratedScene g = generateScene(
      parseScene(R"({"format": "radfmm-scene", "version": 1, "shapes": [{"type": "quad",
          "corners": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]], "reflectance": [0.5,0.5,0.5]}]})",
                 "test.json", "."),
      2);
  ASSERT_EQ(g.reached, 2);
  RgbField colour(2, 3);
  colour << 2.0, -1.0, std::nan(""), 0.0, 0.5, 1.0;
  const std::filesystem::path out = dir_ / "q.ply";
  writeColouredMesh(g, colour, out);
  SceneMesh back;
  back.request_face_colors();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::FaceColor;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(back, out.string(), options));
  EXPECT_EQ(back.color(OpenMesh::FaceHandle(0)),
            SceneMesh::Color(255, 0, 0));  // clamped; NaN black
  EXPECT_EQ(back.color(OpenMesh::FaceHandle(1)), SceneMesh::Color(0, 128, 255));

  // Refused before anything is written
  const std::filesystem::path nowhere = dir_ / "no-such-folder" / "q.ply";
  EXPECT_NE(inputErrorOf([&] { writeColouredMesh(g, colour, nowhere); }).find("does not exist"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(nowhere.parent_path()));
  EXPECT_NE(inputErrorOf([&] { writeColouredMesh(g, colour, dir_ / "q.obj"); }).find(".ply"),
            std::string::npos);
  EXPECT_NE(inputErrorOf([&] {
              writeColouredMesh(g, colour.topRows(1), dir_ / "r.ply");
            }).find("1 face colours given for 2 patches"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "r.ply"));
}

// Zero-area triangles: collinear corners (kept by OpenMesh) and a repeated
// vertex (dropped by OpenMesh's importer) are left out and counted, with a
// note; "strict": true refuses them. Real models carry such triangles (two
// of 47 test models were refused for one each).
TEST_F(SceneMeshFiles, ZeroAreaTrianglesAreDroppedAndCounted) {
  write("part.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
        "f 1 2 3\nf 1 2 4\nf 1 1 3\n");  // good; collinear; repeated vertex
  const SceneDescription scene = loadScene(meshScene("part.obj"));
  const auto& mesh = std::get<MeshSpec>(scene.shapes[0].geometry);
  ASSERT_EQ(mesh.faces.rows(), 1);
  EXPECT_EQ(mesh.degenerateDropped, 2);
  const GeneratedScene g = generateScene(scene, 16);
  EXPECT_EQ(g.reached, 16);  // the one good triangle, s = 2
  bool noted = false;
  for (const std::string& m : g.messages) {
    noted = noted || m == "shape 'part': dropped 2 zero-area triangles of 'part.obj' "
                          "(\"strict\": true refuses them)";
  }
  EXPECT_TRUE(noted);
  EXPECT_NE(inputErrorOf([&] { loadScene(meshScene("part.obj", R"(, "strict": true)")); })
                .find("part.obj': triangle 1 has zero area (1 such; \"strict\": true refuses"),
            std::string::npos);
  // Only degenerate triangles: nothing left to load
  write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  EXPECT_NE(inputErrorOf([&] { loadScene(meshScene("flat.obj")); })
                .find("flat.obj' has no triangle of non-zero area"),
            std::string::npos);
}

// Binary STL stores each triangle's corners by value; OpenMesh merges equal
// positions, so a triangle with two equal corners has a repeated vertex and
// is dropped by its reader: counted, not refused.
TEST_F(SceneMeshFiles, StlTriangleWithTwoEqualCornersIsDropped) {
  std::string stl(80, ' ');
  const auto put32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) stl.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  const auto putFloat = [&](float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    put32(bits);
  };
  const float triangles[2][9] = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 0, 1, 0, 0, 1, 0, 0}};
  put32(2);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) putFloat(k == 2 ? 1.0F : 0.0F);  // facet normal
    for (float v : t) putFloat(v);
    stl += std::string(2, '\0');  // attribute byte count
  }
  write("part.stl", stl);
  const SceneDescription scene = loadScene(meshScene("part.stl"));
  const auto& mesh = std::get<MeshSpec>(scene.shapes[0].geometry);
  EXPECT_EQ(mesh.faces.rows(), 1);
  EXPECT_EQ(mesh.degenerateDropped, 1);
  EXPECT_NE(inputErrorOf([&] { loadScene(meshScene("part.stl", R"(, "strict": true)")); })
                .find("1 of its 2 faces have a repeated vertex"),
            std::string::npos);
}

// Three triangles on one edge (a "book") and a fourth whose winding
// disagrees with its neighbour's: not a manifold, which radiosity does not
// need. All four load; each refines by its own splits (4^s children, area
// exact, winding kept).
TEST_F(SceneMeshFiles, NonManifoldMeshLoadsAsSeparateTriangles) {
  write("book.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 1 1 1\n"
        "f 1 2 3\nf 2 1 4\nf 1 2 5\nf 2 3 6\n");
  const SceneDescription scene = loadScene(meshScene("book.obj"));
  const auto& mesh = std::get<MeshSpec>(scene.shapes[0].geometry);
  ASSERT_EQ(mesh.faces.rows(), 4);
  EXPECT_EQ(mesh.degenerateDropped, 0);
  const double area = meshArea(mesh);
  for (int s = 0; s <= 2; ++s) {
    const SceneMesh refined = refineMesh(mesh, s);
    ASSERT_EQ(static_cast<Index>(refined.n_faces()), 4 << (2 * s)) << "s = " << s;
    double refinedArea = 0.0;
    for (const auto face : refined.faces()) {
      std::vector<Vec3> v;
      for (const auto fv : face.vertices()) v.push_back(toVec3(refined.point(fv)));
      refinedArea += 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).norm();
    }
    // Midpoint splits keep every facet: the area to rounding
    EXPECT_NEAR(refinedArea, area, 1e-14 * area) << "s = " << s;
  }
  const GeneratedScene g = generateScene(scene, 64);
  EXPECT_EQ(g.reached, 64);
  // Each child keeps its parent's normal and place: 16 patches per face,
  // faces 0 and 1 facing +z, face 2 (the third on edge 1-2) facing -y
  for (Index i = 0; i < 32; ++i) EXPECT_NEAR(g.patches.normal(i, 2), 1.0, 1e-12) << i;
  for (Index i = 32; i < 48; ++i) EXPECT_NEAR(g.patches.normal(i, 1), -1.0, 1e-12) << i;
}

}  // namespace
}  // namespace radfmm
