// `radfmm render`: the scene as its camera sees it, lit by a solved
// radiosity (or in its reflectance), as a PNG, with no display or GPU:
// primary rays by Embree (render/renderer.hpp). Views for the seed's
// Figures 1 to 8: the plain rendering, the box grid (--boxes), one box's
// proxy or check surface (--surface), and a per-patch error map against a
// reference result (--error-against).

#include <fmt/core.h>

#include <cmath>
#include <optional>

#include "cli/commands.hpp"
#include "cli/output_paths.hpp"
#include "cli/scene_loading.hpp"
#include "cli/surface_args.hpp"
#include "analysis/errors.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "render/box_overlays.hpp"
#include "render/colour_map.hpp"
#include "render/error_map.hpp"
#include "render/png_file.hpp"
#include "render/radiosity_input.hpp"
#include "render/renderer.hpp"
#include "render/tone_map.hpp"
#include "render/view_camera.hpp"

namespace radfmm::cli {

namespace {

// Wider lines than this are not lines; more decades than this underflow
// the scale's low end in double for any error (and no map needs them).
constexpr double kMaxLineWidth = 64.0;
constexpr double kMaxErrorDecades = 30.0;

// Largest image side and supersampling factor accepted.
constexpr int kMaxSide = 16384;
constexpr int kMaxSamples = 8;
// The default height is this fraction of the width (4:3).
constexpr double kDefaultAspect = 4.0 / 3.0;

struct RenderArgs {
  std::string scene;
  long n = 0;
  std::string radiosity, out;
  int width = 1024, height = 0, samples = 1;
  std::vector<double> camera, up, background = {0.0, 0.0, 0.0};
  double fov = 0.0, lineWidth = 0.0;
  bool smooth = false, gamma = false, quiet = false;
  int boxes = 0;
  std::string surface;
  std::vector<double> boxAt, viewDir;
  bool context = false;
  SurfaceArgs surfaces;
  std::string errorAgainst;
  double errorMax = 0.0, errorDecades = 0.0;
};

Vec3 toVec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// An option of three comma-separated numbers (a point, direction or colour).
CLI::Option* addTripleOption(CLI::App* cmd, const char* name, std::vector<double>& target,
                             const std::string& help) {
  return cmd->add_option(name, target, help)->delimiter(',')->expected(3);
}

void validate(const RenderArgs& args) {
  checkOutputPath(args.out, "--out");
  if (std::filesystem::path(args.out).extension() != ".png") {
    throw InputError(fmt::format("--out {}: must end in .png", args.out));
  }
  if (args.width < 1 || args.width > kMaxSide) {
    throw InputError(fmt::format("--width must be in [1, {}]", kMaxSide));
  }
  if (args.height < 0 || args.height > kMaxSide) {
    throw InputError(fmt::format("--height must be in [1, {}] (0: 3/4 of the width)", kMaxSide));
  }
  if (args.samples < 1 || args.samples > kMaxSamples) {
    throw InputError(fmt::format("--samples must be in [1, {}]", kMaxSamples));
  }
  if (static_cast<long>(std::max(args.width, args.height)) * args.samples > kMaxSide) {
    throw InputError(fmt::format(
        "--samples {}: the traced image would pass {} pixels per side; lower --samples or "
        "the size",
        args.samples, kMaxSide));
  }
  for (double c : args.background) {
    if (!(c >= 0.0 && c <= 1.0)) throw InputError("--background: each channel in [0, 1]");
  }
  if (args.lineWidth < 0.0 || !std::isfinite(args.lineWidth) || args.lineWidth > kMaxLineWidth) {
    throw InputError(fmt::format("--line-width must be in (0, {}] pixels (0: automatic)",
                                 kMaxLineWidth));
  }
  // 0 is the default, "the scene's own field of view"
  if (args.fov != 0.0 && !(args.fov > 0.0 && args.fov < 180.0)) {
    throw InputError("--fov must be in (0, 180) degrees");
  }
  if (!args.camera.empty() && !args.viewDir.empty()) {
    throw InputError("--camera and --view-dir both place the camera: give one");
  }
  if (!args.surface.empty() && args.boxes < 1) {
    throw InputError("--surface needs --boxes K: the grid the box belongs to");
  }
  if (args.boxes < 0) throw InputError("--boxes must be >= 1");
  if ((!args.boxAt.empty() || !args.viewDir.empty() || args.context) && args.surface.empty()) {
    throw InputError("--box-at, --view-dir and --context go with --surface; give --surface too");
  }
  if (!args.viewDir.empty() && !(toVec3(args.viewDir).norm() > 0.0)) {
    throw InputError("--view-dir must not be zero");
  }
  if (!args.errorAgainst.empty() && args.radiosity.empty()) {
    throw InputError("--error-against needs --radiosity: the result whose error is shown");
  }
  if (args.errorMax < 0.0 || !std::isfinite(args.errorMax)) {
    throw InputError("--error-max must be positive (0: the largest error)");
  }
  if (args.errorDecades < 0.0 || !std::isfinite(args.errorDecades) ||
      args.errorDecades > kMaxErrorDecades) {
    throw InputError(fmt::format("--error-decades must be in (0, {}] (0: linear scale)",
                                 kMaxErrorDecades));
  }
}

// --camera, --up and --fov over the scene's camera.
Camera chooseCamera(const RenderArgs& args, const GeneratedScene& scene, double aspect,
                    const std::optional<BoxSurfaceView>& surfaceView) {
  Camera camera = sceneCamera(scene, aspect);
  if (!args.up.empty()) camera.up = toVec3(args.up);
  if (args.fov > 0.0) camera.fovDeg = args.fov;
  if (!args.camera.empty()) {
    camera.position = toVec3(args.camera);
    camera.lookAt = Vec3(args.camera[3], args.camera[4], args.camera[5]);
  } else if (surfaceView) {
    if (!args.viewDir.empty()) camera.position = camera.lookAt + toVec3(args.viewDir);
    camera = framingCamera(camera, surfaceView->focusCentre, surfaceView->focusRadius, aspect);
  }
  return camera;
}

void runRender(const RenderArgs& args) {
  validate(args);
  const SurfaceOptions surfaceOptions = toSurfaceOptions(args.surfaces);
  const std::optional<BoxSurfaceKind> surfaceKind =
      args.surface.empty() ? std::nullopt
                           : std::optional(parseBoxSurfaceKind(args.surface, "--surface"));
  const GeneratedScene scene = loadAndGenerate(args.scene, args.n, args.quiet);
  const std::string label = fmt::format("{} at --n {}", args.scene, args.n);

  // What each patch shows: radiosity, its error, or (no result) its colour
  const ToneMap tone = args.gamma ? ToneMap::Gamma : ToneMap::LinearClamp;
  RgbField value = args.radiosity.empty() ? displayColour(scene.patches)
                                          : readRadiosityFor(args.radiosity, scene.patches, label);
  DisplayMap display = [tone](const Vec3& v) { return toneMap(v, tone); };
  std::optional<ErrorScale> errorScale;
  if (!args.errorAgainst.empty()) {
    const RgbField reference = readRadiosityFor(args.errorAgainst, scene.patches, label);
    const Eigen::VectorXd error = patchError(value, reference);
    // The statistics of analysis/errors.hpp, as `compare` prints them (the
    // map shows each patch's largest channel, whose maximum is max_abs)
    const ErrorReport stats = compareRadiosity(value, reference);
    ErrorScale scale;
    scale.max = args.errorMax > 0.0 ? args.errorMax : error.maxCoeff();
    if (!(scale.max > 0.0)) scale.max = 1.0;  // no error anywhere: any scale shows it
    scale.decades = args.errorDecades;
    value = error.replicate(1, 3);
    display = [scale](const Vec3& v) { return viridis(errorPosition(v.x(), scale)); };
    errorScale = scale;
    if (!args.quiet) {
      fmt::print(stderr, "error against {}: max_abs {:.4e}, mean_abs {:.4e} (as `compare`); map {} "
                 "up to {:.3e}\n",
                 args.errorAgainst, stats.all.maxAbs, stats.all.meanAbs,
                 scale.decades > 0 ? fmt::format("log, {:g} decades", scale.decades) : "linear",
                 scale.max);
    }
  }

  // Overlays
  Overlay overlay;
  std::optional<BoxSurfaceView> surfaceView;
  if (surfaceKind) {
    const std::optional<Vec3> near =
        args.boxAt.empty() ? std::nullopt : std::optional(toVec3(args.boxAt));
    surfaceView =
        boxSurfaceView(scene.patches, args.boxes, near, *surfaceKind, surfaceOptions, args.context);
    overlay.add(surfaceView->overlay);
    if (!args.quiet) {
      fmt::print(stderr, "box {} of K = {}: {} patches; {} {}: {} triangles\n", surfaceView->box,
                 args.boxes, surfaceView->boxPatches, args.surface, surfaceView->strategy,
                 surfaceView->triangles);
    }
  } else if (args.boxes > 0) {
    overlay.add(boxGridOverlay(scene.patches, args.boxes));
  }

  // Render, add the legend, write
  RenderSettings settings;
  settings.width = args.width;
  settings.height = args.height > 0
                        ? args.height
                        : std::max(1, static_cast<int>(std::lround(args.width / kDefaultAspect)));
  settings.samples = args.samples;
  settings.smooth = args.smooth;
  settings.background = toVec3(args.background);
  settings.lineWidth = args.lineWidth;
  const double aspect = static_cast<double>(settings.width) / settings.height;
  const Camera camera = chooseCamera(args, scene, aspect, surfaceView);
  Timer timer;
  RenderTimes times;
  Image image = renderScene(scene, value, display, camera, overlay, settings, &times);
  if (errorScale) {
    image = besideEachOther(
        image, errorLegend(*errorScale, image.height(), settings.background, "abs error"),
        settings.background);
  }
  writePng(image, args.out);
  if (!args.quiet) {
    fmt::print(stderr,
               "render: {} x {} pixels, {} ray{} per pixel, {}{}: build {:.3f} s, rays {:.3f} s, "
               "lines {:.3f} s, total {:.3f} s with the PNG -> {}\n",
               image.width(), image.height(), settings.samples * settings.samples,
               settings.samples > 1 ? "s" : "", args.smooth ? "smooth" : "flat",
               errorScale ? ", error map" : fmt::format(", {}", toneMapName(tone)),
               times.buildSeconds, times.traceSeconds, times.linesSeconds, timer.seconds(),
               args.out);
  }
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render the scene from its camera as a PNG: each pixel the radiosity of the patch it "
      "sees (flat or --smooth), with optional box grid, box surface and error map views");
  cmd->add_option("--scene", args->scene, "Scene file (JSON, see scenes/README.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--n", args->n, "About how many triangles: the N the result was solved at")
      ->required();
  cmd->add_option("--radiosity", args->radiosity,
                  "Result CSV of `radfmm solve` for this scene and N (default: show each "
                  "patch's reflectance, emitters by their emission's colour)");
  cmd->add_option("--out", args->out, "Output image (.png)")->required();
  cmd->add_option("--width", args->width, "Image width in pixels")->capture_default_str();
  cmd->add_option("--height", args->height, "Image height in pixels (default: 3/4 of the width)");
  cmd->add_option("--samples", args->samples,
                  "Anti-aliasing: S x S rays per pixel, box filtered (1: one ray through each "
                  "pixel's centre)")
      ->capture_default_str();
  cmd->add_option("--camera", args->camera,
                  "px,py,pz,tx,ty,tz: camera position and look-at point (default: the scene "
                  "file's camera; with --surface, one framing the box and its surface from the "
                  "scene camera's direction)")
      ->delimiter(',')
      ->expected(6);
  addTripleOption(cmd, "--up", args->up, "x,y,z: the camera's up direction");
  cmd->add_option("--fov", args->fov, "Vertical field of view in degrees");
  cmd->add_flag("--smooth", args->smooth,
                "Interpolate vertex values (area-weighted means of the faces around each "
                "vertex) instead of flat patches");
  cmd->add_flag("--gamma", args->gamma,
                "Tone map clamp(R)^(1/2.2) instead of the seed's linear clamp to [0, 1]");
  addTripleOption(cmd, "--background", args->background, "r,g,b in [0, 1]: where no patch is hit");
  cmd->add_option("--line-width", args->lineWidth,
                  "Width of overlay lines in pixels (default: width / 640, at least 1)");
  const char* views = "Views (the seed's Figures 3 to 8)";
  cmd->add_option("--boxes", args->boxes,
                  "K: draw the wireframe of the non-empty boxes of the K^3 grid (Figure 3); "
                  "with --surface, the grid of the box shown")
      ->group(views);
  cmd->add_option("--surface", args->surface,
                  "Draw one box's s-proxy | s-check | r-proxy | r-check surface, for the "
                  "strategy of the options below, with the box's own patches (Figures 4 to 7)")
      ->group(views);
  cmd->add_flag("--context", args->context,
                "With --surface: draw the rest of the scene too, dimmed (it hides the parts of "
                "the surface behind it)")
      ->group(views);
  addTripleOption(cmd, "--view-dir", args->viewDir,
                  "x,y,z: with --surface, look at the box from this direction (default: the "
                  "scene camera's), framing the box and its surface")
      ->group(views);
  addTripleOption(cmd, "--box-at", args->boxAt,
                  "x,y,z: with --surface, the box holding the patch nearest this point "
                  "(default: the box with the most patches)")
      ->group(views);
  addSurfaceOptions(cmd, args->surfaces, views);
  cmd->add_option("--error-against", args->errorAgainst,
                  "Reference result CSV: colour each patch by max_c |R - R_ref| (viridis, "
                  "legend at the right) instead of its radiosity (Figure 8)")
      ->group(views);
  cmd->add_option("--error-max", args->errorMax,
                  "Top of the error colour map (default: the largest error); larger errors "
                  "show its colour")
      ->group(views);
  cmd->add_option("--error-decades", args->errorDecades,
                  "Log error scale spanning this many decades below --error-max (default 0: "
                  "linear from 0)")
      ->group(views);
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args] { runRender(*args); });
}

}  // namespace radfmm::cli
