// The scene file reader (scene/scene_file.hpp): valid files parse to the
// shapes they describe, and every kind of bad input is an InputError whose
// one-line message names the source, the JSON path and the problem.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "scene/generate.hpp"
#include "scene/json_reader.hpp"
#include "scene/scene_file.hpp"
#include "temp_dir.hpp"

namespace radfmm {
namespace {

const std::string kSphere =
    R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5]})";

std::string sceneWith(const std::string& shapes) {
  return R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + shapes + "]}";
}

SceneDescription parse(const std::string& text) { return parseScene(text, "test.json", "."); }

// The message of the InputError `action` throws, failing the test if it
// throws nothing or something else.
std::string inputErrorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return {};
}

// Asserts that parsing `text` fails with a message holding every part.
void expectParseError(const std::string& text, const std::vector<std::string>& parts) {
  const std::string message = inputErrorOf([&] { parse(text); });
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos)
        << "message: " << message << "\nmissing: " << part;
  }
  // One line, so the CLI prints it as one
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(SceneFile, ParsesEveryShapeType) {
  const SceneDescription scene = parse(R"({
    "format": "radfmm-scene", "version": 1, "name": "all", "description": "every type",
    "camera": {"position": [0, 0, -5], "look_at": [0, 0, 0]},
    "shapes": [
      {"type": "sphere", "center": [1, 2, 3], "radius": 2, "inward": true, "reflectance": [0.1, 0.2, 0.3]},
      {"type": "quad", "name": "q", "corners": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]], "reflectance": [0, 0, 0],
       "emission": [1, 2, 3]},
      {"type": "disk", "center": [0, 0, 1], "normal": [0, 0, 2], "radius": 0.5, "reflectance": [0.5, 0.5, 0.5]},
      {"type": "box", "min": [0, 0, 0], "max": [1, 2, 3], "inward": true, "open": ["-z", "+y"],
       "reflectance": [0.5, 0.5, 0.5]},
      {"type": "box", "transform": [[2, 0, 0, 1], [0, 3, 0, 1], [0, 0, 4, 1]], "reflectance": [0.5, 0.5, 0.5]}
    ]})");
  EXPECT_EQ(scene.name, "all");
  EXPECT_EQ(scene.description, "every type");
  ASSERT_TRUE(scene.camera.has_value());
  EXPECT_EQ(scene.camera->up, Vec3::UnitY());  // documented default
  EXPECT_EQ(scene.camera->fovDeg, 40.0);
  ASSERT_EQ(scene.shapes.size(), 5u);
  EXPECT_EQ(scene.shapes[0].name, "sphere#0");  // default name "<type>#<index>"
  EXPECT_EQ(scene.shapes[1].name, "q");
  EXPECT_EQ(shapeTypeName(scene.shapes[3]), "box");

  const auto& sphere = std::get<SphereSpec>(scene.shapes[0].geometry);
  EXPECT_EQ(sphere.center, Vec3(1, 2, 3));
  EXPECT_EQ(sphere.radius, 2.0);
  EXPECT_TRUE(sphere.inward);
  EXPECT_EQ(scene.shapes[0].emission, Vec3::Zero());  // default emission
  EXPECT_EQ(scene.shapes[1].emission, Vec3(1, 2, 3));
  EXPECT_EQ(std::get<DiskSpec>(scene.shapes[2].geometry).normal, Vec3::UnitZ());  // normalised

  const auto& box = std::get<BoxSpec>(scene.shapes[3].geometry);
  EXPECT_TRUE(box.inward);
  EXPECT_EQ(box.open, (std::array<bool, 6>{false, false, false, true, true, false}));
  EXPECT_EQ(box.worldFromUnit.leftCols<3>().diagonal(), Vec3(1, 2, 3));
  const auto& transformed = std::get<BoxSpec>(scene.shapes[4].geometry);
  EXPECT_EQ(transformed.worldFromUnit(1, 1), 3.0);
  EXPECT_EQ(transformed.worldFromUnit.col(3), Vec3(1, 1, 1));
}

TEST(SceneFile, MalformedJsonGivesLineAndByte) {
  expectParseError("{\"format\": \"radfmm-scene\",\n \"version\": 1,\n \"shapes\": [}",
                   {"test.json", "invalid JSON", "line 3", "byte"});
}

TEST(SceneFile, TruncatedJson) {
  const std::string whole = sceneWith(kSphere);
  expectParseError(whole.substr(0, whole.size() / 2),
                   {"test.json", "invalid JSON", "unexpected end of input"});
  expectParseError("", {"test.json", "invalid JSON"});
}

TEST(SceneFile, WrongType) {
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": "1", "reflectance": [0.5, 0.5, 0.5]})"),
      {"test.json: shapes[0].radius: expected a number, got the string \"1\""});
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].center", "expected an array of 3"});
  expectParseError(R"({"format": "radfmm-scene", "version": 1, "shapes": {}})",
                   {"shapes", "expected an array"});
}

TEST(SceneFile, UnknownShapeType) {
  expectParseError(
      sceneWith(
          R"({"type": "spere", "center": [0, 0, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5]})"),
      {"test.json: shapes[0].type: unknown shape type 'spere' (did you mean 'sphere'?)"});
}

TEST(SceneFile, UnknownKeySuggestsNearest) {
  expectParseError(
      sceneWith(
          kSphere + "," +
          R"({"type": "sphere", "center": [0, 0, 0], "radious": 1, "reflectance": [0.5, 0.5, 0.5]})"),
      {"test.json: shapes[1]: unknown key 'radious' (did you mean 'radius'?)"});
  expectParseError(R"({"format": "radfmm-scene", "version": 1, "shape": []})",
                   {"test.json: unknown key 'shape' (did you mean 'shapes'?)"});
  expectParseError(R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + kSphere +
                       R"(], "camera": {"position": [0, 0, 1], "look_at": [0, 0, 0], "fov": 30}})",
                   {"camera: unknown key 'fov' (did you mean 'fov_deg'?)"});
  // Far from every valid key: the valid ones are listed instead
  expectParseError(
      sceneWith(R"({"type": "disk", "center": [0, 0, 0], "normal": [0, 0, 1], "radius": 1,
                    "reflectance": [0.5, 0.5, 0.5], "colour": [1, 0, 0]})"),
      {"shapes[0]: unknown key 'colour' (valid: type, name, reflectance, emission, center"});
}

TEST(SceneFile, MissingRequiredKeys) {
  expectParseError(R"({"format": "radfmm-scene", "version": 1})",
                   {"missing required key 'shapes'"});
  expectParseError(R"({"version": 1, "shapes": []})", {"missing required key 'format'"});
  expectParseError(R"({"format": "radfmm-scene", "shapes": []})",
                   {"missing required key 'version'"});
  expectParseError(sceneWith(R"({"type": "sphere", "center": [0, 0, 0], "radius": 1})"),
                   {"shapes[0]: missing required key 'reflectance'"});
  expectParseError(sceneWith(R"({"type": "box", "reflectance": [0.5, 0.5, 0.5]})"),
                   {"shapes[0]: missing required key 'min' and 'max', or 'transform'"});
  expectParseError(sceneWith(""), {"test.json: shapes: the scene has no shapes"});
}

TEST(SceneFile, MissingMeshFile) {
  expectParseError(
      sceneWith(R"({"type": "mesh", "file": "no/such/mesh.obj", "reflectance": [0.5, 0.5, 0.5]})"),
      {"test.json: shapes[0].file", "mesh.obj", "does not exist"});
  expectParseError(
      sceneWith(R"({"type": "mesh", "file": "mesh.xyz", "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].file", "unsupported mesh format '.xyz'"});
}

TEST(SceneFile, NonFiniteNumbers) {
  // 1e999 is valid JSON syntax but overflows a double to infinity
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 1e999, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5]})"),
      {"test.json: shapes[0].center[1]", "1e999", "not a finite number"});
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": -1e999, "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].radius", "not a finite number"});
  // JSON has no NaN literal; the string is a type error
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": ["NaN", 0, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].center[0]: expected a number, got the string \"NaN\""});
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": NaN, "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].radius", "invalid JSON"});
}

TEST(SceneFile, ReflectanceOutsideUnitInterval) {
  // rho = 1 is excluded: a lossless surface makes I - D F singular in a closed scene
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "reflectance": [1.0, 0.5, 0.5]})"),
      {"test.json: shapes[0].reflectance[0]: reflectance must be in [0, 1), got 1"});
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "reflectance": [0.5, -0.1, 0.5]})"),
      {"shapes[0].reflectance[1]: reflectance must be in [0, 1), got -0.1"});
}

TEST(SceneFile, NegativeEmission) {
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "reflectance": [0.5, 0.5, 0.5],
                    "emission": [1, 1, -0.5]})"),
      {"shapes[0].emission[2]: emission must be >= 0, got -0.5"});
}

TEST(SceneFile, OtherVersionsAndFormats) {
  expectParseError(
      R"({"format": "radfmm-scene", "version": 2, "shapes": []})",
      {"test.json: version: version 2 is not supported (this radfmm reads version 1)"});
  expectParseError(R"({"format": "radfmm-scene", "version": 1.5, "shapes": []})",
                   {"version: expected an integer, got 1.5"});
  expectParseError(R"({"format": "radfmm-scene", "version": 1e300, "shapes": []})",
                   {"version: expected an integer"});
  expectParseError(R"({"format": "other", "version": 1, "shapes": []})",
                   {"format: expected \"radfmm-scene\""});
  expectParseError("[1, 2]", {"test.json: expected a scene object"});
}

TEST(SceneFile, GeometryChecks) {
  expectParseError(
      sceneWith(
          R"({"type": "sphere", "center": [0, 0, 0], "radius": 0, "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].radius: must be > 0, got 0"});
  expectParseError(
      sceneWith(R"({"type": "disk", "center": [0, 0, 0], "normal": [0, 0, 0], "radius": 1,
                                 "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[0].normal: must be non-zero"});
  // A bow-tie (corners out of order) has no front
  expectParseError(sceneWith(R"({"type": "quad", "corners": [[0,0,0],[1,0,0],[0,1,0],[1,1,0]],
                                 "reflectance": [0.5, 0.5, 0.5]})"),
                   {"shapes[0].corners: corners do not form a convex quad"});
  expectParseError(sceneWith(R"({"type": "box", "min": [0, 0, 0], "max": [1, 0, 1],
                                 "reflectance": [0.5, 0.5, 0.5]})"),
                   {"shapes[0].max: must exceed 'min' on every axis (axis y"});
  expectParseError(sceneWith(R"({"type": "box", "transform": [1,0,0,0, 0,1,0,0, 1,1,0,0],
                                 "reflectance": [0.5, 0.5, 0.5]})"),
                   {"shapes[0].transform: transform is singular"});
  expectParseError(sceneWith(R"({"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "open": ["-w"],
                                 "reflectance": [0.5, 0.5, 0.5]})"),
                   {"shapes[0].open[0]: unknown face '-w'"});
  expectParseError(
      sceneWith(kSphere + "," + R"({"type": "sphere", "name": "sphere#0", "center": [5, 0, 0],
                                 "radius": 1, "reflectance": [0.5, 0.5, 0.5]})"),
      {"shapes[1]: duplicate shape name 'sphere#0'"});
  expectParseError(
      R"({"format": "radfmm-scene", "version": 1, "shapes": [)" + kSphere +
          R"(], "camera": {"position": [0, 0, 1], "look_at": [0, 0, 0], "up": [0, 0, 2]}})",
      {"camera.up: must not be parallel to the view direction"});
}

TEST(SceneFile, ControlCharactersInMessagesAreEscaped) {
  // A key "sha<newline>es" (JSON escape \n): the message stays one line
  expectParseError(R"({"format": "radfmm-scene", "version": 1, "sha\nes": []})",
                   {"test.json: unknown key 'sha\\nes'"});
  expectParseError(R"({"format": "radfmm-scene", "version": 1, "shapes": [], "a\u0001": 1})",
                   {"unknown key 'a\\x01'"});
}

TEST(SceneFile, DuplicateKeys) {
  // nlohmann would keep the last value silently; a duplicate is a copy-paste slip
  expectParseError(sceneWith(R"({"type": "sphere", "center": [0, 0, 0], "radius": 1, "radius": 2,
                    "reflectance": [0.5, 0.5, 0.5]})"),
                   {"test.json: shapes[0].radius: duplicate key 'radius'"});
}

TEST(SceneFile, NonPositiveN) {
  const SceneDescription scene = parse(sceneWith(kSphere));
  for (const Index n : {Index{0}, Index{-5}}) {
    const std::string message = inputErrorOf([&] { generateScene(scene, n); });
    EXPECT_NE(message.find("--n must be positive"), std::string::npos) << message;
  }
}

TEST(SceneFile, LoadNamesTheFile) {
  const std::filesystem::path dir = testing::freshTestDir("radfmm-test-scene-file-load");
  const std::filesystem::path file = dir / "bad.json";
  std::ofstream(file) << sceneWith(R"({"type": "sphere", "center": [0, 0, 0], "radius": 1})");
  const std::string message = inputErrorOf([&] { loadScene(file); });
  EXPECT_EQ(message.rfind(file.string() + ": shapes[0]: missing required key 'reflectance'", 0), 0u)
      << message;
  std::ofstream(file) << sceneWith(kSphere);
  const SceneDescription scene = loadScene(file);
  EXPECT_EQ(scene.name, "bad");  // the file's stem when no name is given
  EXPECT_EQ(scene.sourceFile, file);
  std::filesystem::remove_all(dir);

  const std::string missing = inputErrorOf([&] { loadScene(dir / "none.json"); });
  EXPECT_NE(missing.find("none.json: scene file does not exist"), std::string::npos) << missing;
}

TEST(SceneFile, EditDistance) {
  EXPECT_EQ(editDistance("radious", "radius"), 1u);
  EXPECT_EQ(editDistance("", "abc"), 3u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(suggestWord("emision", {"emission", "reflectance"}), " (did you mean 'emission'?)");
}

}  // namespace
}  // namespace radfmm
