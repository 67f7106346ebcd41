#include "scene/scene_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "scene/json_reader.hpp"
#include "scene/mesh_file.hpp"

namespace radfmm {

namespace {

constexpr const char* kFormatName = "radfmm-scene";
constexpr long long kFormatVersion = 1;
// Largest fov_deg below a half turn; a pinhole cannot see 180 degrees.
constexpr double kMaxFovDeg = 180.0;
// A 3x3 map is singular, or vectors parallel, below this relative size.
constexpr double kRelativeSingular = 1e-12;

// RGB in [0, 1) (reflectance) or [0, inf) (emission), each channel checked.
Vec3 readColour(const JsonField& field, bool isReflectance) {
  const std::vector<JsonField> channels = field.array(3);
  Vec3 rgb;
  for (int k = 0; k < 3; ++k) {
    rgb[k] = channels[k].number();
    if (isReflectance && !(rgb[k] >= 0.0 && rgb[k] < 1.0)) {
      channels[k].fail(fmt::format("reflectance must be in [0, 1), got {}", rgb[k]));
    }
    if (!isReflectance && !(rgb[k] >= 0.0)) {
      channels[k].fail(fmt::format("emission must be >= 0, got {}", rgb[k]));
    }
  }
  return rgb;
}

// Fails when the linear part is singular relative to the lengths of its
// columns: scale-free, so 1e-8 and 1e8 scenes both pass, and computed on unit
// columns, so that a 1e300 scale neither overflows nor underflows.
void checkNonSingular(const JsonField& field, const Affine3x4& m) {
  Eigen::Matrix3d unitColumns = m.leftCols<3>();
  for (int k = 0; k < 3; ++k) unitColumns.col(k) /= unitColumns.col(k).stableNorm();
  if (!(std::abs(unitColumns.determinant()) > kRelativeSingular)) {
    field.fail("transform is singular (its 3x3 part has zero determinant)");
  }
}

Camera readCamera(const JsonField& field) {
  field.requireObject({"position", "look_at", "up", "fov_deg"});
  Camera camera;
  camera.position = field.at("position").vec3();
  camera.lookAt = field.at("look_at").vec3();
  if (const auto up = field.find("up")) camera.up = up->vec3();
  if (const auto fov = field.find("fov_deg")) {
    camera.fovDeg = fov->positive();
    if (!(camera.fovDeg < kMaxFovDeg))
      fov->fail(fmt::format("must be < 180, got {}", camera.fovDeg));
  }
  const Vec3 view = camera.lookAt - camera.position;
  if (!(view.norm() > 0.0)) field.at("look_at").fail("must differ from position");
  if (!(view.normalized().cross(camera.up).norm() > kRelativeSingular * camera.up.norm())) {
    field.at("up").fail("must not be parallel to the view direction (or zero)");
  }
  return camera;
}

SphereSpec readSphere(const JsonField& field) {
  field.requireObject({"type", "name", "reflectance", "emission", "center", "radius", "inward"});
  SphereSpec sphere;
  sphere.center = field.at("center").vec3();
  sphere.radius = field.at("radius").positive();
  if (const auto inward = field.find("inward")) sphere.inward = inward->boolean();
  return sphere;
}

QuadSpec readQuad(const JsonField& field) {
  field.requireObject({"type", "name", "reflectance", "emission", "corners"});
  const JsonField cornersField = field.at("corners");
  const std::vector<JsonField> corners = cornersField.array(4);
  QuadSpec quad;
  for (int k = 0; k < 4; ++k) quad.corners[k] = corners[k].vec3();
  // Convex and counter-clockwise: every corner turns the same way as the
  // front normal (c1 - c0) x (c3 - c0) (a bilinear grid needs no more)
  const auto& c = quad.corners;
  const Vec3 front = (c[1] - c[0]).cross(c[3] - c[0]);
  for (int k = 0; k < 4; ++k) {
    const Vec3 turn = (c[(k + 1) % 4] - c[k]).cross(c[(k + 3) % 4] - c[k]);
    if (!(turn.dot(front) > kRelativeSingular * front.squaredNorm())) {
      cornersField.fail(fmt::format(
          "corners do not form a convex quad, counter-clockwise seen from the front (at corner {})",
          k));
    }
  }
  return quad;
}

DiskSpec readDisk(const JsonField& field) {
  field.requireObject({"type", "name", "reflectance", "emission", "center", "normal", "radius"});
  DiskSpec disk;
  disk.center = field.at("center").vec3();
  const Vec3 normal = field.at("normal").vec3();
  if (!(normal.norm() > 0.0)) field.at("normal").fail("must be non-zero");
  disk.normal = normal.normalized();
  disk.radius = field.at("radius").positive();
  return disk;
}

BoxSpec readBox(const JsonField& field) {
  field.requireObject(
      {"type", "name", "reflectance", "emission", "min", "max", "transform", "inward", "open"});
  BoxSpec box;
  const bool corners = field.has("min") || field.has("max");
  if (corners && field.has("transform"))
    field.fail("give either 'min' and 'max' or 'transform', not both");
  if (corners) {
    const Vec3 lo = field.at("min").vec3();
    const Vec3 hi = field.at("max").vec3();
    for (int k = 0; k < 3; ++k) {
      if (!(lo[k] < hi[k])) {
        field.at("max").fail(fmt::format("must exceed 'min' on every axis (axis {}: {} <= {})",
                                         "xyz"[k], hi[k], lo[k]));
      }
    }
    box.worldFromUnit.leftCols<3>() = (hi - lo).asDiagonal();
    box.worldFromUnit.col(3) = lo;
  } else if (field.has("transform")) {
    box.worldFromUnit = field.at("transform").matrix3x4();
    checkNonSingular(field.at("transform"), box.worldFromUnit);
  } else {
    field.fail("missing required key 'min' and 'max', or 'transform'");
  }
  if (const auto inward = field.find("inward")) box.inward = inward->boolean();
  if (const auto open = field.find("open")) {
    for (const JsonField& face : open->array()) {
      const std::string name = face.string();
      const auto it = std::find(kBoxFaceNames.begin(), kBoxFaceNames.end(), name);
      if (it == kBoxFaceNames.end()) {
        face.fail(fmt::format("unknown face '{}'{}", name,
                              suggestWord(name, {"-x", "+x", "-y", "+y", "-z", "+z"})));
      }
      box.open[static_cast<std::size_t>(it - kBoxFaceNames.begin())] = true;
    }
    if (std::all_of(box.open.begin(), box.open.end(), [](bool b) { return b; })) {
      open->fail("all six faces are open: the box has no surface");
    }
  }
  return box;
}

MeshSpec readMesh(const JsonField& field, const std::string& sourceName,
                  const std::filesystem::path& baseDir) {
  field.requireObject({"type", "name", "reflectance", "emission", "file", "transform", "strict"});
  const JsonField fileField = field.at("file");
  std::filesystem::path file = fileField.string();
  if (file.empty()) fileField.fail("must not be empty");
  if (file.is_relative()) file = baseDir / file;
  Affine3x4 worldFromFile = Affine3x4::Identity();
  if (const auto transform = field.find("transform")) {
    worldFromFile = transform->matrix3x4();
    checkNonSingular(*transform, worldFromFile);
  }
  MeshReadOptions options;
  if (const auto strict = field.find("strict")) options.strict = strict->boolean();
  return readMeshFile(file, worldFromFile, fmt::format("{}: {}", sourceName, fileField.path()),
                      options);
}

ShapeSpec readShape(const JsonField& field, std::size_t index, const std::string& sourceName,
                    const std::filesystem::path& baseDir) {
  if (!field.json().is_object()) field.fail("expected a shape object");
  const JsonField typeField = field.at("type");
  const std::string type = typeField.string();
  ShapeSpec shape;
  // Geometry first: it checks the keys allowed for this type
  if (type == "sphere") {
    shape.geometry = readSphere(field);
  } else if (type == "quad") {
    shape.geometry = readQuad(field);
  } else if (type == "disk") {
    shape.geometry = readDisk(field);
  } else if (type == "box") {
    shape.geometry = readBox(field);
  } else if (type == "mesh") {
    shape.geometry = readMesh(field, sourceName, baseDir);
  } else {
    typeField.fail(fmt::format("unknown shape type '{}'{}", type,
                               suggestWord(type, {"sphere", "quad", "disk", "box", "mesh"})));
  }
  shape.name = fmt::format("{}#{}", type, index);
  if (const auto name = field.find("name")) {
    shape.name = name->string();
    if (shape.name.empty()) name->fail("must not be empty");
  }
  shape.reflectance = readColour(field.at("reflectance"), true);
  if (const auto emission = field.find("emission")) shape.emission = readColour(*emission, false);
  return shape;
}

}  // namespace

std::string shapeTypeName(const ShapeSpec& shape) {
  constexpr std::array<const char*, 5> kNames = {"sphere", "quad", "disk", "box", "mesh"};
  static_assert(std::variant_size_v<ShapeForm> == kNames.size());
  return kNames[shape.geometry.index()];
}

SceneDescription parseScene(const std::string& text, const std::string& sourceName,
                            const std::filesystem::path& baseDir) {
  const nlohmann::json json = parseJsonText(text, sourceName);
  const JsonField root(json, "", sourceName);
  if (!json.is_object()) root.fail("expected a scene object {\"format\": \"radfmm-scene\", ...}");

  // Format and version before keys: a newer file may have keys this one lacks
  const JsonField format = root.at("format");
  if (format.string() != kFormatName) {
    format.fail(fmt::format("expected \"{}\", got \"{}\"", kFormatName, format.string()));
  }
  const JsonField version = root.at("version");
  if (version.integer() != kFormatVersion) {
    version.fail(fmt::format("version {} is not supported (this radfmm reads version {})",
                             version.json().dump(), kFormatVersion));
  }
  root.requireObject({"format", "version", "name", "description", "camera", "shapes"});

  SceneDescription scene;
  scene.name = std::filesystem::path(sourceName).stem().string();
  if (const auto name = root.find("name")) scene.name = name->string();
  if (const auto description = root.find("description")) scene.description = description->string();
  if (const auto camera = root.find("camera")) scene.camera = readCamera(*camera);

  // Shapes, with unique names so that reports and errors are unambiguous
  const JsonField shapes = root.at("shapes");
  const std::vector<JsonField> items = shapes.array();
  if (items.empty()) shapes.fail("the scene has no shapes");
  std::set<std::string> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    scene.shapes.push_back(readShape(items[i], i, sourceName, baseDir));
    if (!names.insert(scene.shapes.back().name).second) {
      items[i].fail(fmt::format("duplicate shape name '{}'", scene.shapes.back().name));
    }
  }
  return scene;
}

SceneDescription loadScene(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(fmt::format("{}: scene file does not exist", file.string()));
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) {
    throw InputError(fmt::format("{}: scene file cannot be read", file.string()));
  }
  SceneDescription scene = parseScene(text.str(), file.string(), file.parent_path());
  scene.sourceFile = file;
  return scene;
}

}  // namespace radfmm
