#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "scene/generate.hpp"
#include "scene/scene_mesh.hpp"

namespace radfmm {

namespace {

constexpr double kColourLevels = 255.0;

// [0, 1] -> 0..255; NaN shows as black, values outside are clamped.
unsigned char colourByte(double c) {
  if (std::isnan(c)) return 0;
  return static_cast<unsigned char>(std::lround(std::clamp(c, 0.0, 1.0) * kColourLevels));
}

bool hasPlyExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".ply";
}

}  // namespace

void writeColouredMesh(const GeneratedScene& scene, const RgbField& faceColour,
                       const std::filesystem::path& out) {
  // Check what can be checked before writing anything
  if (faceColour.rows() != scene.meshFaces.rows()) {
    throw InputError(fmt::format("{}: {} face colours given for {} patches", out.string(),
                                 faceColour.rows(), scene.meshFaces.rows()));
  }
  if (!hasPlyExtension(out)) {
    throw InputError(
        fmt::format("{}: coloured meshes are written as PLY; use a .ply name", out.string()));
  }

  // Rebuild the indexed mesh in patch order, with one colour per face
  SceneMesh mesh;
  mesh.request_face_colors();
  std::vector<OpenMesh::VertexHandle> vs;
  vs.reserve(static_cast<std::size_t>(scene.meshVertices.rows()));
  for (Index v = 0; v < scene.meshVertices.rows(); ++v) {
    vs.push_back(mesh.add_vertex(toPoint(scene.meshVertices.row(v).transpose())));
  }
  for (Index f = 0; f < scene.meshFaces.rows(); ++f) {
    const auto& row = scene.meshFaces.row(f);
    const auto face = mesh.add_face(vs[row(0)], vs[row(1)], vs[row(2)]);
    if (!face.is_valid()) throw std::logic_error("writeColouredMesh: OpenMesh rejected a face");
    mesh.set_color(face,
                   SceneMesh::Color(colourByte(faceColour(f, 0)), colourByte(faceColour(f, 1)),
                                    colourByte(faceColour(f, 2))));
  }

  // Written whole or not at all (core/atomic_file.hpp)
  writeFileAtomically(out, [&](std::ostream& stream) {
    OpenMesh::IO::Options options;
    options += OpenMesh::IO::Options::Binary;
    options += OpenMesh::IO::Options::FaceColor;
    if (!OpenMesh::IO::write_mesh(mesh, stream, ".ply", options)) {
      throw InputError(fmt::format("{}: OpenMesh could not write the mesh", out.string()));
    }
  });
}

}  // namespace radfmm
