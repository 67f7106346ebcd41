// The renderer against independent truths: pixels whose content follows
// from the pinhole camera by hand (a red patch is red, the emitter is the
// brightest, the background is the background colour), image sizes, the
// PNG file, smooth shading of a linear field, the colour map, error maps,
// the box overlays, and clear errors for radiosity files of another scene.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/error.hpp"
#include "io/result_csv.hpp"
#include "methods/direct.hpp"
#include "render/bitmap_font.hpp"
#include "render/box_overlays.hpp"
#include "render/colour_map.hpp"
#include "render/error_map.hpp"
#include "render/png_file.hpp"
#include "render/radiosity_input.hpp"
#include "render/renderer.hpp"
#include "render/tone_map.hpp"
#include "render/vertex_values.hpp"
#include "render/view_camera.hpp"
#include "scene/generate.hpp"
#include "scene/scene_file.hpp"
#include "solver/jacobi.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

namespace fs = std::filesystem;

// Camera at z = 5 looking down -z with y up, 60 degree vertical field of
// view: image right is +x, image up is +y. On the plane z = 0 a point (x, y)
// lands at pixel x = W/2 (1 + x / (5 tan 30 * W/H)), y = H/2 (1 - y / (5 tan 30)).
// The plane z = 0 holds a red quad (x < -0.1) and a white one (x > 0.1),
// both facing the camera; a light quad at z = 2 faces them from above the
// middle (y in [1.2, 1.7]), seen from behind by the camera (both sides are
// drawn). Everything lies within |y| <= 1.7, |x| <= 2, so the image's
// corners (beyond x = 3.8, y = 2.9 on the plane) are background.
constexpr const char* kTestScene = R"({
  "format": "radfmm-scene", "version": 1, "name": "render-test",
  "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 60},
  "shapes": [
    {"type": "quad", "name": "red", "reflectance": [0.8, 0.1, 0.1],
     "corners": [[-2, -1, 0], [-0.1, -1, 0], [-0.1, 1, 0], [-2, 1, 0]]},
    {"type": "quad", "name": "white", "reflectance": [0.7, 0.7, 0.7],
     "corners": [[0.1, -1, 0], [2, -1, 0], [2, 1, 0], [0.1, 1, 0]]},
    {"type": "quad", "name": "light", "reflectance": [0, 0, 0], "emission": [30, 30, 30],
     "corners": [[-0.25, 1.2, 2], [-0.25, 1.7, 2], [0.25, 1.7, 2], [0.25, 1.2, 2]]}
  ]})";
constexpr int kWidth = 160, kHeight = 120;
const Vec3 kBackground(0.2, 0.3, 0.4);

// Pixel of world point (x, y, z) for the camera above (depth 5 - z).
std::pair<int, int> pixelOf(double x, double y, double z) {
  const double t = std::tan(std::numbers::pi / 6.0) * (5.0 - z);
  const double aspect = static_cast<double>(kWidth) / kHeight;
  return {static_cast<int>(std::floor(0.5 * kWidth * (1.0 + x / (t * aspect)))),
          static_cast<int>(std::floor(0.5 * kHeight * (1.0 - y / t)))};
}

struct Solved {
  GeneratedScene scene;
  RgbField radiosity;
};

const Solved& solvedTestScene() {
  static const Solved solved = [] {
    Solved s;
    s.scene = generateScene(parseScene(kTestScene, "render-test", "."), 400);
    auto op = makeDirectOperator(s.scene.patches, Precision::Double);
    s.radiosity = solveJacobi(*op, s.scene.patches, {.iterations = 10}).radiosity;
    return s;
  }();
  return solved;
}

RenderSettings smallSettings() {
  RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  settings.background = kBackground;
  return settings;
}

Image renderTestScene(const RenderSettings& settings, ToneMap tone = ToneMap::LinearClamp) {
  const Solved& s = solvedTestScene();
  const DisplayMap display = [tone](const Vec3& v) { return toneMap(v, tone); };
  return renderScene(s.scene, s.radiosity, display, *s.scene.camera, Overlay{}, settings);
}

// Images hold float display values: equal to the colour set within float rounding.
constexpr double kFloatTolerance = 1e-6;

TEST(Render, KnownPixelsShowTheirPatches) {
  const Image image = renderTestScene(smallSettings());
  ASSERT_EQ(image.width(), kWidth);
  ASSERT_EQ(image.height(), kHeight);

  // The red patch is red: its reflectance (0.8, 0.1, 0.1) times the light it gets
  const auto [rx, ry] = pixelOf(-1.0, 0.0, 0.0);
  const Vec3 red = image.at(rx, ry);
  EXPECT_GT(red.x(), 0.1) << "the red patch should be lit";
  // 0.8 / 0.1 = 8 times in the reflectance; 4 leaves room for the inter-reflected part.
  EXPECT_GT(red.x(), 4.0 * red.y());
  EXPECT_GT(red.x(), 4.0 * red.z());

  // The white patch is grey: equal channels (reflectance equal, light white)
  const auto [wx, wy] = pixelOf(1.0, 0.0, 0.0);
  const Vec3 white = image.at(wx, wy);
  EXPECT_GT(white.x(), 0.1);
  // Channels differ only by the red patch's reflected light: under 10% here.
  EXPECT_NEAR(white.y(), white.x(), 0.1 * white.x());

  // The emitter is the brightest pixel of the image (radiosity 30, clamped to 1)
  const auto [lx, ly] = pixelOf(0.0, 1.45, 2.0);
  const Vec3 light = image.at(lx, ly);
  EXPECT_NEAR(light.minCoeff(), 1.0, kFloatTolerance);
  double brightest = 0.0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) brightest = std::max(brightest, image.at(x, y).sum());
  }
  EXPECT_NEAR(light.sum(), brightest, kFloatTolerance);

  // The corners and the gap between the quads (|x| < 0.1) are background
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{kWidth - 1, 0}, std::pair{0, kHeight - 1},
                             std::pair{kWidth - 1, kHeight - 1}, pixelOf(0.0, -0.5, 0.0)}) {
    EXPECT_NEAR((image.at(x, y) - kBackground).cwiseAbs().maxCoeff(), 0.0, kFloatTolerance)
        << "pixel " << x << ", " << y;
  }
}

TEST(Render, PatchValueIsShownUnchangedWhenFlat) {
  // Flat shading shows the hit patch's own value: the pixel at the red
  // quad's point equals the tone map of one of the red patches' radiosities.
  const Solved& s = solvedTestScene();
  const Image image = renderTestScene(smallSettings());
  const auto [x, y] = pixelOf(-1.0, 0.0, 0.0);
  double nearest = 1e9;
  for (Index i = 0; i < s.scene.patches.size(); ++i) {
    if (s.scene.patches.shape[static_cast<size_t>(i)] != 0) continue;
    nearest = std::min(
        nearest, (toneMap(s.radiosity.row(i).transpose(), ToneMap::LinearClamp) - image.at(x, y))
                     .cwiseAbs()
                     .maxCoeff());
  }
  EXPECT_NEAR(nearest, 0.0, kFloatTolerance);
}

TEST(Render, ImageSizeIsWhatWasAskedWithAndWithoutSupersampling) {
  for (int samples : {1, 3}) {
    RenderSettings settings = smallSettings();
    settings.width = 97;
    settings.height = 41;
    settings.samples = samples;
    const Image image = renderTestScene(settings);
    EXPECT_EQ(image.width(), 97) << samples;
    EXPECT_EQ(image.height(), 41) << samples;
  }
}

TEST(Render, GammaBrightensWithoutChangingBackgroundOrEmitter) {
  const Image linear = renderTestScene(smallSettings());
  const Image gamma = renderTestScene(smallSettings(), ToneMap::Gamma);
  const auto [rx, ry] = pixelOf(-1.0, 0.0, 0.0);
  // clamp(R)^(1/2.2) per channel; 1e-5: both images store float display
  // values (7 digits), and the power amplifies their rounding by at most 1/2.2
  // times the value's relative error over it.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(gamma.at(rx, ry)(c), std::pow(linear.at(rx, ry)(c), 1.0 / 2.2), 1e-5);
  }
  const auto [lx, ly] = pixelOf(0.0, 1.45, 2.0);
  EXPECT_NEAR(gamma.at(lx, ly).minCoeff(), 1.0, kFloatTolerance);
  EXPECT_NEAR((gamma.at(0, 0) - kBackground).cwiseAbs().maxCoeff(), 0.0, kFloatTolerance);
}

TEST(Render, SmoothShadingReproducesALinearField) {
  // Patch value = its centre's x; smooth shading interpolates area-weighted
  // vertex means, which on a linear field are within one triangle's size of
  // the field at the hit point (exact at interior vertices of symmetric
  // fans, off by up to the edge length at the quad's border).
  const Solved& s = solvedTestScene();
  RgbField field(s.scene.patches.size(), 3);
  for (Index i = 0; i < field.rows(); ++i) field.row(i).setConstant(s.scene.patches.centre(i, 0));
  // Display a value v as grey (v + 2) / 4, so x in [-2, 2] maps into [0, 1].
  const DisplayMap grey = [](const Vec3& v) { return Vec3::Constant((v.x() + 2.0) / 4.0); };
  RenderSettings settings = smallSettings();
  settings.smooth = true;
  const Image image = renderScene(s.scene, field, grey, *s.scene.camera, Overlay{}, settings);
  // Triangles of ~400 over an area of 7.6: edges about 0.2 long.
  const double edge = 0.2;
  for (double x : {-1.5, -1.0, -0.5, 0.5, 1.0, 1.5}) {
    const auto [px, py] = pixelOf(x, 0.3, 0.0);
    const double shown = 4.0 * image.at(px, py).x() - 2.0;
    EXPECT_NEAR(shown, x, edge) << "at x = " << x;
  }
}

TEST(Render, AreaWeightedVertexValues) {
  // Two triangles sharing an edge, areas 1 and 3, values 1 and 5: shared
  // vertices get (1 * 1 + 3 * 5) / 4 = 4, the others their face's value.
  Eigen::Matrix<int, Eigen::Dynamic, 3> faces(2, 3);
  faces << 0, 1, 2, 1, 3, 2;
  const Eigen::VectorXd area = Eigen::Vector2d(1.0, 3.0);
  RgbField value(2, 3);
  value.row(0).setConstant(1.0);
  value.row(1).setConstant(5.0);
  const RgbField v = areaWeightedVertexValues(4, faces, area, value);
  EXPECT_DOUBLE_EQ(v(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(v(1, 1), 4.0);
  EXPECT_DOUBLE_EQ(v(2, 2), 4.0);
  EXPECT_DOUBLE_EQ(v(3, 0), 5.0);
}

TEST(Render, PngHeaderHasTheImageSize) {
  const Image image(37, 23, Vec3(1.0, 0.5, 0.0));
  const std::vector<unsigned char> png = encodePng(image);
  ASSERT_GT(png.size(), 24u);
  // PNG signature, then the IHDR chunk: width and height big-endian at bytes 16 and 20.
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[12], 'I');
  const auto be32 = [&](size_t at) {
    return (png[at] << 24) | (png[at + 1] << 16) | (png[at + 2] << 8) | png[at + 3];
  };
  EXPECT_EQ(be32(16), 37);
  EXPECT_EQ(be32(20), 23);
  EXPECT_EQ(toByte(0.5), 128);  // round(127.5) = 128
  EXPECT_EQ(toByte(2.0), 255);
}

TEST(Render, CameraProjectsOntoTheRayItCasts) {
  // project() inverts direction(): a point along the ray through (x, y)
  // lands at (x, y). Checked at a tilted, off-axis camera.
  Camera c;
  c.position = Vec3(1.0, 2.0, 3.0);
  c.lookAt = Vec3(-2.0, 0.5, -1.0);
  c.up = Vec3(0.1, 1.0, 0.2);
  c.fovDeg = 35.0;
  const ViewCamera view(c, 300, 200);
  for (const auto& [x, y] : {std::pair{0.5, 0.5}, std::pair{150.0, 100.0}, std::pair{299.0, 7.0}}) {
    const auto p = view.project(view.eye() + 7.0 * view.direction(x, y));
    ASSERT_TRUE(p.has_value());
    // Double rounding through a normalise and a divide: 1e-9 pixels.
    EXPECT_NEAR(p->x, x, 1e-9);
    EXPECT_NEAR(p->y, y, 1e-9);
  }
  EXPECT_FALSE(view.project(view.eye() - view.forward()).has_value());
  Camera bad = c;
  bad.up = bad.lookAt - bad.position;
  EXPECT_THROW(ViewCamera(bad, 10, 10), InputError);
}

TEST(Render, ViridisEndsAndRisesInLightness) {
  // Its published end points (matplotlib's first and last entries), which the
  // table holds as they are: 1e-12 is rounding of the interpolation weights.
  EXPECT_NEAR((viridis(0.0) - Vec3(0.267004, 0.004874, 0.329415)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((viridis(1.0) - Vec3(0.993248, 0.906157, 0.143936)).norm(), 0.0, 1e-12);
  // A perceptual map must rise monotonically in luminance (Rec. 709 weights of
  // the display values, a proxy for lightness that suffices for the order).
  double last = -1.0;
  for (int k = 0; k <= 100; ++k) {
    const Vec3 c = viridis(k / 100.0);
    const double luminance = 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z();
    EXPECT_GT(luminance, last) << "t = " << k / 100.0;
    last = luminance;
  }
}

TEST(Render, ErrorScaleAndTicks) {
  RgbField a(2, 3), b(2, 3);
  a << 1.0, 2.0, 3.0, 0.5, 0.5, 0.5;
  b << 1.0, 2.5, 2.9, 0.5, 0.5, 0.5;
  const Eigen::VectorXd e = patchError(a, b);
  EXPECT_DOUBLE_EQ(e(0), 0.5);  // the largest channel's |difference|
  EXPECT_DOUBLE_EQ(e(1), 0.0);
  const ErrorScale linear{0.004, 0.0};
  // Exact arithmetic on these values: EXPECT_DOUBLE_EQ (4 ulps).
  EXPECT_DOUBLE_EQ(errorPosition(0.002, linear), 0.5);
  EXPECT_DOUBLE_EQ(errorPosition(1.0, linear), 1.0);  // clamped
  EXPECT_EQ(errorTicks(linear).size(), 5u);
  const ErrorScale log{1e-2, 3.0};
  EXPECT_NEAR(errorPosition(1e-4, log), 1.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(errorPosition(0.0, log), 0.0);
  const std::vector<double> ticks = errorTicks(log);  // 1e-5, 1e-4, 1e-3, 1e-2
  ASSERT_EQ(ticks.size(), 4u);
  // Powers of ten made by repeated multiplication: a few ulps (1e-18 at 1e-4).
  EXPECT_NEAR(ticks[1], 1e-4, 1e-18);
  const Image legend = errorLegend(linear, 300, Vec3::Zero(), "abs error");
  EXPECT_EQ(legend.height(), 300);
  EXPECT_GT(legend.width(), textWidth("abs error", 1));
}

TEST(Render, BoxGridOverlayDrawsEachEdgeOnce) {
  // A closed cube's surface touches all 8 boxes of K = 2: the grid's lines
  // along each axis are 3 x 3 lines of 2 edges, 54 edges in all.
  const GeneratedScene cube =
      generateScene(parseScene(R"({"format": "radfmm-scene", "version": 1, "shapes": [
        {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "reflectance": [0.5, 0.5, 0.5]}]})",
                               "cube", "."),
                    600);
  EXPECT_EQ(boxGridOverlay(cube.patches, 2).segments.size(), 54u);
  EXPECT_EQ(boxGridOverlay(cube.patches, 1).segments.size(), 12u);
}

TEST(Render, BoxSurfaceViewsDrawTheSurfaceTheMethodsBuild) {
  const GeneratedScene& scene = solvedTestScene().scene;
  SurfaceOptions o;
  o.proxies = 20;
  o.checks = 80;
  // subset: the picks, each one of the box's patches
  const BoxSurfaceView proxy =
      boxSurfaceView(scene.patches, 2, std::nullopt, BoxSurfaceKind::SProxy, o);
  EXPECT_EQ(proxy.strategy, "subset");
  EXPECT_EQ(static_cast<Index>(proxy.overlay.patchColours.size()),
            std::min<Index>(20, proxy.boxPatches));
  EXPECT_EQ(proxy.overlay.segments.size(), 12u);  // the box's cube only
  // icosa around the box: 80 triangles, 3 edges and a normal each, plus the cube
  const BoxSurfaceView rProxy =
      boxSurfaceView(scene.patches, 2, Vec3(1.0, 0.0, 0.0), BoxSurfaceKind::RProxy, o);
  EXPECT_EQ(rProxy.triangles, 20);  // 20 * 4^0 >= P = 20
  EXPECT_EQ(rProxy.overlay.segments.size(), 4u * 20u + 12u);
  // The framing sphere holds the surface, o.radius h from the box centre. The
  // patch centres span more than 3.8 in x (the quads span 4), so the cube's
  // side is at least 3.8 and h = side / (2K) at least 0.95.
  EXPECT_GE(rProxy.focusRadius, o.radius * 0.95);
  // icosa-xyz: one tile per check triangle
  const BoxSurfaceView xyz =
      boxSurfaceView(scene.patches, 2, std::nullopt, BoxSurfaceKind::SCheck, o);
  EXPECT_EQ(xyz.strategy, "icosa-xyz");
  EXPECT_EQ(static_cast<Index>(xyz.overlay.triangles.size()), xyz.triangles);
  // The box's patches alone, or in context: other patches dimmed, the box's at full brightness
  EXPECT_EQ(static_cast<Index>(proxy.overlay.onlyPatches.size()), proxy.boxPatches);
  const BoxSurfaceView inContext =
      boxSurfaceView(scene.patches, 2, std::nullopt, BoxSurfaceKind::SProxy, o, true);
  EXPECT_TRUE(inContext.overlay.onlyPatches.empty());
  EXPECT_EQ((inContext.overlay.patchBrightness.array() == 1.0).count(), proxy.boxPatches);
  EXPECT_EQ((inContext.overlay.patchBrightness.array() == kContextBrightness).count(),
            scene.patches.size() - proxy.boxPatches);
}

class RadiosityFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::freshTestDir("radfmm_render_test");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RadiosityFile, MatchingFileIsRead) {
  const Solved& s = solvedTestScene();
  const fs::path file = dir_ / "ok.csv";
  writeResultCsv(file, s.scene.patches, s.radiosity);
  const RgbField r = readRadiosityFor(file, s.scene.patches, "test at --n 400");
  // Written with 10 significant digits.
  EXPECT_NEAR((r - s.radiosity).cwiseAbs().maxCoeff(), 0.0, 1e-8 * s.radiosity.maxCoeff());
}

TEST_F(RadiosityFile, MissingOrMismatchedFileIsAnInputErrorNamingIt) {
  const Solved& s = solvedTestScene();
  const auto messageOf = [&](const fs::path& file) -> std::string {
    try {
      readRadiosityFor(file, s.scene.patches, "test at --n 400");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const fs::path missing = dir_ / "missing.csv";
  EXPECT_NE(messageOf(missing).find(missing.string()), std::string::npos) << messageOf(missing);

  // Another N: a different row count
  const GeneratedScene other = generateScene(parseScene(kTestScene, "render-test", "."), 200);
  const fs::path fewer = dir_ / "fewer.csv";
  writeResultCsv(fewer, other.patches, RgbField::Zero(other.patches.size(), 3));
  const std::string m = messageOf(fewer);
  EXPECT_NE(m.find(fewer.string()), std::string::npos) << m;
  EXPECT_NE(m.find(std::to_string(other.patches.size())), std::string::npos) << m;

  // The same count, other triangles: centres differ
  Patches moved = s.scene.patches;
  moved.centre.col(0).array() += 0.5;
  const fs::path shifted = dir_ / "shifted.csv";
  writeResultCsv(shifted, moved, s.radiosity);
  EXPECT_NE(messageOf(shifted).find(shifted.string()), std::string::npos) << messageOf(shifted);
}

}  // namespace
}  // namespace radfmm
