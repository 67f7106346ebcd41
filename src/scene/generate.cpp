#include "scene/generate.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "scene/resolution.hpp"

namespace radfmm {

namespace {

// A generation that misses n by more than this is flagged in the messages.
constexpr double kReportTolerance = 0.10;
// 1e8 patches already need ~10 GB of patch data; beyond it is a typo.
constexpr Index kMaxTriangles = 100'000'000;

double percentOff(Index reached, Index requested) {
  return 100.0 * static_cast<double>(reached - requested) / static_cast<double>(requested);
}

}  // namespace

std::string withThousands(Index value) {
  const std::string digits = std::to_string(value < 0 ? -value : value);
  std::string out;
  for (std::size_t k = 0; k < digits.size(); ++k) {
    if (k > 0 && (digits.size() - k) % 3 == 0) out += ',';
    out += digits[k];
  }
  return value < 0 ? "-" + out : out;
}

GeneratedScene generateScene(const SceneDescription& scene, Index n) {
  if (n <= 0) throw InputError(fmt::format("--n must be positive, got {}", n));
  if (n > kMaxTriangles) {
    throw InputError(fmt::format("--n {} is too large (at most {})", withThousands(n),
                                 withThousands(kMaxTriangles)));
  }
  if (scene.shapes.empty()) throw InputError(fmt::format("scene '{}' has no shapes", scene.name));

  GeneratedScene out;
  out.sceneName = scene.name;
  out.camera = scene.camera;
  out.requested = n;

  // Mesh every shape at its chosen level
  const std::vector<int> levels = chooseLevels(scene.shapes, n);
  double totalArea = 0.0;
  for (const ShapeSpec& shape : scene.shapes) totalArea += shapeArea(shape);
  std::vector<SceneMesh> meshes;
  Index vertexCount = 0;
  for (std::size_t s = 0; s < scene.shapes.size(); ++s) {
    const ShapeSpec& shape = scene.shapes[s];
    meshes.push_back(buildShape(shape, levels[s]));
    const Index faces = static_cast<Index>(meshes.back().n_faces());
    out.reached += faces;
    vertexCount += static_cast<Index>(meshes.back().n_vertices());
    out.shapeNames.push_back(shape.name);
    out.shapes.push_back(
        ShapeReport{shape.name, shapeTypeName(shape),
                    std::llround(static_cast<double>(n) * shapeArea(shape) / totalArea), faces,
                    levelDetail(shape, levels[s])});
  }

  // Flatten shape by shape, face by face
  Eigen::Matrix<double, Eigen::Dynamic, 9> triangles(out.reached, 9);
  RgbField rho(out.reached, 3), emission(out.reached, 3);
  std::vector<int> shapeOf(static_cast<std::size_t>(out.reached));
  out.meshVertices.resize(vertexCount, 3);
  out.meshFaces.resize(out.reached, 3);
  Index patch = 0, vertexOffset = 0;
  for (std::size_t s = 0; s < meshes.size(); ++s) {
    const SceneMesh& mesh = meshes[s];
    for (const auto v : mesh.vertices()) {
      out.meshVertices.row(vertexOffset + v.idx()) = toVec3(mesh.point(v)).transpose();
    }
    for (const auto face : mesh.faces()) {
      int k = 0;
      for (const auto fv : face.vertices()) {
        triangles.row(patch).segment<3>(3 * k) = toVec3(mesh.point(fv)).transpose();
        out.meshFaces(patch, k) = static_cast<int>(vertexOffset + fv.idx());
        ++k;
      }
      rho.row(patch) = scene.shapes[s].reflectance.transpose();
      emission.row(patch) = scene.shapes[s].emission.transpose();
      shapeOf[static_cast<std::size_t>(patch)] = static_cast<int>(s);
      ++patch;
    }
    vertexOffset += static_cast<Index>(mesh.n_vertices());
  }
  out.patches = makePatches(triangles, rho, emission, std::move(shapeOf), out.shapeNames);

  // Notes for the user
  out.messages.push_back(fmt::format("N reached {} of {} ({:+.1f}%)", withThousands(out.reached),
                                     withThousands(n), percentOff(out.reached, n)));
  for (const ShapeSpec& shape : scene.shapes) {
    if (const auto* mesh = std::get_if<MeshSpec>(&shape.geometry);
        mesh && mesh->degenerateDropped > 0) {
      out.messages.push_back(fmt::format(
          "shape '{}': dropped {} zero-area triangle{} of '{}' (\"strict\": true refuses them)",
          shape.name, mesh->degenerateDropped, mesh->degenerateDropped == 1 ? "" : "s",
          mesh->file.filename().string()));
    }
    if (const auto* mesh = std::get_if<MeshSpec>(&shape.geometry);
        mesh && mesh->polygonsTriangulated > 0) {
      out.messages.push_back(fmt::format(
          "shape '{}': triangulated {} of the {} faces of '{}' (polygons, as fans from their "
          "first vertex): {} triangles before refinement",
          shape.name, mesh->polygonsTriangulated, mesh->fileFaces, mesh->file.filename().string(),
          mesh->faces.rows()));
    }
  }
  if (std::abs(percentOff(out.reached, n)) > 100.0 * kReportTolerance) {
    Index fewest = 0;
    for (const ShapeSpec& shape : scene.shapes) fewest += triangleCount(shape, minLevel(shape));
    const std::string why = out.reached == fewest
                                ? "the fewest these shapes allow"
                                : "no single shape's next resolution comes closer";
    out.messages.push_back(
        fmt::format("outside 10%: nearest achievable N is {} ({}), {:+.1f}% from the requested {}",
                    withThousands(out.reached), why, percentOff(out.reached, n), withThousands(n)));
  }
  return out;
}

RgbField displayColour(const Patches& patches) {
  RgbField colour = patches.rho;
  for (Index i = 0; i < patches.size(); ++i) {
    const double brightest = patches.emission.row(i).maxCoeff();
    if (brightest > 0.0) colour.row(i) = patches.emission.row(i) / brightest;
  }
  return colour;
}

}  // namespace radfmm
