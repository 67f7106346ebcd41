#include "render/renderer.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/timer.hpp"
#include "render/line_raster.hpp"
#include "render/ray_caster.hpp"
#include "render/vertex_values.hpp"
#include "render/view_camera.hpp"

namespace radfmm {

namespace {

// Default line width: 1.6 pixels at 1024 wide, growing with the image.
constexpr double kLineWidthPerPixel = 1.0 / 640.0;

// What a sample shows, from the hit of its ray.
class Shader {
 public:
  Shader(const GeneratedScene& scene, const RgbField& patchValue, const DisplayMap& display,
         const Overlay& overlay, bool smooth)
      : scene_(scene),
        patchValue_(patchValue),
        display_(display),
        overlay_(overlay),
        smooth_(smooth) {
    const Index n = scene.patches.size();
    if (smooth) {
      vertexValue_ = areaWeightedVertexValues(scene.meshVertices.rows(), scene.meshFaces,
                                              scene.patches.area, patchValue);
    }
    fixedColour_.assign(static_cast<size_t>(n), -1);
    for (size_t k = 0; k < overlay.patchColours.size(); ++k) {
      const Index id = overlay.patchColours[k].first;
      if (id < 0 || id >= n) throw std::invalid_argument("Overlay: patch id out of range");
      fixedColour_[static_cast<size_t>(id)] = static_cast<int>(k);
    }
    if (overlay.patchBrightness.size() != 0 && overlay.patchBrightness.size() != n) {
      throw std::invalid_argument("Overlay: one brightness per patch");
    }
  }

  Vec3 patchColour(Index patch, double u, double v) const {
    const int fixed = fixedColour_[static_cast<size_t>(patch)];
    if (fixed >= 0) return overlay_.patchColours[static_cast<size_t>(fixed)].second;
    Vec3 value;
    if (smooth_) {
      const auto f = scene_.meshFaces.row(patch);
      value = ((1.0 - u - v) * vertexValue_.row(f(0)) + u * vertexValue_.row(f(1)) +
               v * vertexValue_.row(f(2)))
                  .transpose();
    } else {
      value = patchValue_.row(patch).transpose();
    }
    Vec3 colour = display_(value);
    if (overlay_.patchBrightness.size() != 0) colour *= overlay_.patchBrightness(patch);
    return colour;
  }

 private:
  const GeneratedScene& scene_;
  const RgbField& patchValue_;
  const DisplayMap& display_;
  const Overlay& overlay_;
  bool smooth_;
  RgbField vertexValue_;
  std::vector<int> fixedColour_;  // #N: index into overlay.patchColours, or -1
};

// The overlay's solid triangles as one indexed mesh.
std::pair<Vec3Field, Eigen::Matrix<int, Eigen::Dynamic, 3>> tileMesh(
    const std::vector<OverlayTriangle>& triangles) {
  const auto t = static_cast<Index>(triangles.size());
  Vec3Field vertices(3 * t, 3);
  Eigen::Matrix<int, Eigen::Dynamic, 3> faces(t, 3);
  for (Index i = 0; i < t; ++i) {
    for (int k = 0; k < 3; ++k) {
      vertices.row(3 * i + k) =
          triangles[static_cast<size_t>(i)].vertex[static_cast<size_t>(k)].transpose();
      faces(i, k) = static_cast<int>(3 * i + k);
    }
  }
  return {vertices, faces};
}

}  // namespace

std::pair<Vec3, double> boundingSphere(const Vec3Field& points) {
  if (points.rows() == 0) return {Vec3::Zero(), 1.0};
  const Vec3 lo = points.colwise().minCoeff().transpose();
  const Vec3 hi = points.colwise().maxCoeff().transpose();
  const Vec3 centre = 0.5 * (lo + hi);
  double radius = 0.0;
  for (Index i = 0; i < points.rows(); ++i) {
    radius = std::max(radius, (points.row(i).transpose() - centre).norm());
  }
  return {centre, radius > 0.0 ? radius : 1.0};
}

Camera sceneCamera(const GeneratedScene& scene, double aspect) {
  if (scene.camera) return *scene.camera;
  const auto [centre, radius] = boundingSphere(scene.meshVertices);
  return defaultCamera(centre, radius, aspect);
}

Image renderScene(const GeneratedScene& scene, const RgbField& patchValue,
                  const DisplayMap& display, const Camera& camera, const Overlay& overlay,
                  const RenderSettings& settings, RenderTimes* times) {
  if (patchValue.rows() != scene.patches.size()) {
    throw std::invalid_argument("renderScene: one value per patch");
  }
  if (settings.width < 1 || settings.height < 1 || settings.samples < 1) {
    throw std::invalid_argument("renderScene: size and samples must be positive");
  }
  const int s = settings.samples;
  const int width = s * settings.width, height = s * settings.height;
  const ViewCamera view(camera, width, height);
  RenderTimes local;
  Timer timer;

  // The scene's mesh (or the patches asked for) is geometry 0, the
  // overlay's tiles geometry 1; patchOfTriangle maps the traced triangles
  // back to patch ids
  RayCaster caster;
  std::vector<Index> patchOfTriangle = overlay.onlyPatches;
  if (patchOfTriangle.empty()) {
    patchOfTriangle.resize(static_cast<size_t>(scene.patches.size()));
    for (size_t i = 0; i < patchOfTriangle.size(); ++i) patchOfTriangle[i] = static_cast<Index>(i);
  }
  Eigen::Matrix<int, Eigen::Dynamic, 3> faces(static_cast<Index>(patchOfTriangle.size()), 3);
  for (Index t = 0; t < faces.rows(); ++t) {
    const Index id = patchOfTriangle[static_cast<size_t>(t)];
    if (id < 0 || id >= scene.patches.size()) {
      throw std::invalid_argument("Overlay: patch id out of range");
    }
    faces.row(t) = scene.meshFaces.row(id);
  }
  const unsigned sceneGeometry = caster.addMesh(scene.meshVertices, faces);
  if (!overlay.triangles.empty()) {
    const auto [vertices, faces] = tileMesh(overlay.triangles);
    caster.addMesh(vertices, faces);
  }
  caster.commit();
  const Shader shader(scene, patchValue, display, overlay, settings.smooth);
  local.buildSeconds = timer.seconds();
  timer.restart();

  // Primary rays, one per sample, rows in parallel
  Image image(width, height, settings.background);
  std::vector<float> hitDistance(static_cast<size_t>(width) * static_cast<size_t>(height),
                                 std::numeric_limits<float>::infinity());
#pragma omp parallel for schedule(dynamic, 4)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const RayHit hit = caster.intersect(view.eye(), view.direction(x + 0.5, y + 0.5));
      if (!hit.hit) continue;
      hitDistance[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)] =
          static_cast<float>(hit.distance);
      image.set(
          x, y,
          hit.geometry == sceneGeometry
              ? shader.patchColour(patchOfTriangle[static_cast<size_t>(hit.triangle)], hit.u, hit.v)
              : overlay.triangles[static_cast<size_t>(hit.triangle)].colour);
    }
  }
  local.traceSeconds = timer.seconds();
  timer.restart();

  // Lines, at the sampling resolution, then the box filter
  LineStyle style;
  style.width = s * (settings.lineWidth > 0.0 ? settings.lineWidth
                                              : std::max(1.0, kLineWidthPerPixel * settings.width));
  if (!overlay.segments.empty()) drawSegments(image, hitDistance, view, overlay.segments, style);
  Image out = s == 1 ? std::move(image) : downsample(image, s);
  local.linesSeconds = timer.seconds();
  if (times) *times = local;
  return out;
}

}  // namespace radfmm
