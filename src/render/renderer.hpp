#pragma once
// The renderer (issue 6): one primary ray per sample, by Embree, from a
// pinhole camera; each sample shows the value of the patch its ray hits,
// either flat (the patch's own value) or smooth (the area-weighted vertex
// values, render/vertex_values.hpp, interpolated across the triangle with
// the hit's barycentric coordinates), mapped to a display colour (the tone
// map of radiosity, or an error colour map). No lighting is added: radiosity
// is what a diffuse surface sends towards every direction, so it is the
// picture. Overlays (render/overlay.hpp) add lines, tiles and emphasis.
// With samples = S the image is traced at S x S samples per pixel and box
// filtered (anti-aliasing); lines are drawn before the filter.

#include <functional>

#include "render/image.hpp"
#include "render/overlay.hpp"
#include "scene/generate.hpp"

namespace radfmm {

// The display colour (each channel in [0, 1]) of a patch value (e.g. RGB
// radiosity) at a sample. Called concurrently: must not modify state.
using DisplayMap = std::function<Vec3(const Vec3& value)>;

struct RenderSettings {
  int width = 1024;  // pixels
  int height = 768;
  int samples = 1;  // per axis and pixel: S^2 rays per pixel
  bool smooth = false;
  Vec3 background = Vec3::Zero();  // display colour where no ray hits
  double lineWidth = 0.0;          // pixels; 0: width / 640, at least 1
};

struct RenderTimes {
  double buildSeconds = 0.0;  // Embree's acceleration structure
  double traceSeconds = 0.0;  // primary rays and shading
  double linesSeconds = 0.0;  // overlay lines and the supersampling filter
};

// patchValue #N by 3 (N = scene.patches.size()). The camera is validated
// (an InputError naming "camera"). `times`, when given, receives the stages.
Image renderScene(const GeneratedScene& scene, const RgbField& patchValue,
                  const DisplayMap& display, const Camera& camera, const Overlay& overlay,
                  const RenderSettings& settings, RenderTimes* times = nullptr);

// The camera of the scene file, or defaultCamera framing the scene.
Camera sceneCamera(const GeneratedScene& scene, double aspect);

// The centre and radius of a sphere around every vertex of the scene.
std::pair<Vec3, double> boundingSphere(const Vec3Field& points);

}  // namespace radfmm
