#pragma once
// The scene file: what a scene is made of, before it is cut into patches.
//
// Format (JSON, also in scenes/README.md):
//
//   {
//     "format": "radfmm-scene",          required, exactly this string
//     "version": 1,                      required, integer; other versions are an error
//     "name": "...",                     optional, default: the file's stem
//     "description": "...",              optional, free text
//     "camera": {                        optional
//       "position": [x, y, z],           required
//       "look_at":  [x, y, z],           required, != position
//       "up":       [x, y, z],           optional, default [0, 1, 0]; not along the view
//       "fov_deg":  f                    optional, default 40; vertical, in (0, 180)
//     },
//     "shapes": [ shape, ... ]           required, at least one
//   }
//
// Every shape has
//   "type":        "sphere" | "quad" | "disk" | "box" | "mesh"    required
//   "name":        string, unique; default "<type>#<index>"      optional
//   "reflectance": [r, g, b], each finite, in [0, 1)              required
//   "emission":    [r, g, b], each finite, >= 0, power per area  optional, default [0, 0, 0]
// and, by type:
//   sphere: "center": [x,y,z], "radius": r > 0, "inward": bool (default false;
//           true = normals point into the sphere: a room, a furnace).
//   quad:   "corners": [c0, c1, c2, c3], counter-clockwise seen from the front,
//           front normal (c1 - c0) x (c3 - c0); may be slightly non-planar
//           (cut by a bilinear grid), must be convex.
//   disk:   "center", "normal" (non-zero; normalised), "radius" > 0. The front
//           is the side the normal points to.
//   box:    either "min" and "max" (min < max on each axis) or "transform": a
//           3x4 affine matrix (row-major: [[a,b,c,d],[e,f,g,h],[i,j,k,l]] or 12
//           numbers) mapping the unit cube [0,1]^3 to the box (non-singular);
//           "inward": bool (default false; true = normals into the box, a
//           closed room); "open": ["-z", ...] faces to omit, of -x +x -y +y -z +z
//           (named in the unit cube's frame when "transform" is used).
//   mesh:   "file": OBJ, PLY, OFF or STL, relative to the scene file's folder;
//           "transform": 3x4 affine as for box (default identity). Faces keep
//           the file's winding: (v1-v0) x (v2-v0) is the front. Polygons are
//           triangulated as fans from their first vertex.
// A mirroring transform (negative determinant) has its windings reversed, so
// "outward" and "front" keep their meaning.
//
// Any other key is an error that names the file, the JSON path and the nearest
// valid key. Errors are InputError, one line: "<file>: <json path>: <problem>".

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

struct Camera {
  Vec3 position = Vec3::Zero();
  Vec3 lookAt = Vec3::UnitZ();
  Vec3 up = Vec3::UnitY();
  double fovDeg = 40.0;  // vertical field of view
};

// Maps unit-cube (box) or file (mesh) coordinates to world: world = A p + b.
using Affine3x4 = Eigen::Matrix<double, 3, 4>;

struct SphereSpec {
  Vec3 center = Vec3::Zero();
  double radius = 1.0;
  bool inward = false;
};

struct QuadSpec {
  std::array<Vec3, 4> corners;  // counter-clockwise seen from the front
};

struct DiskSpec {
  Vec3 center = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // unit
  double radius = 1.0;
};

// The six faces of the unit cube, in the order of `BoxSpec::open`.
inline constexpr std::array<const char*, 6> kBoxFaceNames = {"-x", "+x", "-y", "+y", "-z", "+z"};

struct BoxSpec {
  Affine3x4 worldFromUnit = Affine3x4::Zero();  // "min"/"max" become a diagonal map
  bool inward = false;
  std::array<bool, 6> open{};  // indexed as kBoxFaceNames
};

// A mesh file, read and triangulated at load time so that every file error is
// a load error. Vertices are already transformed to world coordinates.
struct MeshSpec {
  std::filesystem::path file;                   // resolved path
  Vec3Field vertices;                           // #V by 3, world positions
  Eigen::Matrix<int, Eigen::Dynamic, 3> faces;  // #F0 by 3, indices into vertices
  Index polygonsTriangulated = 0;               // faces of the file with > 3 vertices
  Index fileFaces = 0;                          // faces as stored in the file
  Index degenerateDropped = 0;                  // zero-area faces left out (mesh_file.hpp)
};

using ShapeForm = std::variant<SphereSpec, QuadSpec, DiskSpec, BoxSpec, MeshSpec>;  // a shape's kind and parameters

struct ShapeSpec {
  std::string name;
  Vec3 reflectance = Vec3::Zero();  // RGB, each in [0, 1)
  Vec3 emission = Vec3::Zero();     // RGB, >= 0
  ShapeForm geometry;
};

// "sphere", "quad", "disk", "box" or "mesh".
std::string shapeTypeName(const ShapeSpec& shape);

struct SceneDescription {
  std::string name;
  std::string description;
  std::vector<ShapeSpec> shapes;
  std::optional<Camera> camera;
  std::filesystem::path sourceFile;  // empty for scenes parsed from a string
};

// Reads and parses `file`; every error names it.
SceneDescription loadScene(const std::filesystem::path& file);

// Parses scene text. `sourceName` prefixes error messages; `baseDir` resolves
// relative mesh paths.
SceneDescription parseScene(const std::string& text, const std::string& sourceName,
                            const std::filesystem::path& baseDir);

}  // namespace radfmm
