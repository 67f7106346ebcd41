#pragma once
// From a scene description to N patches: each shape is meshed at the
// resolution that shares N by area (scene/resolution.hpp), and the meshes are
// flattened, shape by shape and face by face, into Patches (face order =
// patch id). The same description and N give the same triangles in the same
// order, bit for bit.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/patches.hpp"
#include "scene/scene_file.hpp"

namespace radfmm {

struct ShapeReport {
  std::string name, type;
  Index target = 0;    // area share of n, rounded
  Index reached = 0;   // triangles made
  std::string detail;  // resolution, e.g. "icosphere f=12"
};

struct GeneratedScene {
  std::string sceneName;
  std::optional<Camera> camera;
  Patches patches;                      // face order = patch id
  std::vector<std::string> shapeNames;  // index = Patches::shape value
  std::vector<ShapeReport> shapes;
  Index requested = 0, reached = 0;
  // Human notes: "N reached 19,840 of 20,000 (-0.8%)", triangulated polygons,
  // "outside 10%: ..."
  std::vector<std::string> messages;
  // The same triangles as an indexed mesh, for writing: vertices are shared
  // within a shape (not between shapes).
  Vec3Field meshVertices;                           // #V by 3 positions
  Eigen::Matrix<int, Eigen::Dynamic, 3> meshFaces;  // #N by 3 rows of meshVertices,
                                                    // row = patch id, patch winding
};

// n triangles in all, emitters included. n <= 0 is an InputError.
GeneratedScene generateScene(const SceneDescription& scene, Index n);

// Writes a binary little-endian PLY with one RGB colour per face (uchar
// red, green, blue; components clamped to [0, 1], mapped to 0..255), which
// MeshLab and Blender read. `faceColour` is #N by 3, one row per patch. The
// file is written next to `out` under a temporary name and renamed, so an
// error leaves no half-written file. `out` must end in ".ply".
void writeColouredMesh(const GeneratedScene& scene, const RgbField& faceColour,
                       const std::filesystem::path& out);

// The colour `radfmm scene` shows: the reflectance, except that an emitting
// patch shows its emission scaled so that its largest channel is 1 (the
// light's colour, whatever its power).
RgbField displayColour(const Patches& patches);

// Number with thousands separators: 19840 -> "19,840".
std::string withThousands(Index value);

}  // namespace radfmm
