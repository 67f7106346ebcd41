// Bad input to the radfmm binary (issue 7, part 3): each case must give one
// clear message that names the file and JSON field, or the option, at fault,
// exit non-zero (2 for bad input, 1 for CLI11's usage errors) and leave no
// output file, nor a temporary of one, behind.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <unistd.h>
#include <utility>
#include <vector>

#include "cli_fixture.hpp"

namespace {

using namespace radfmm::testing;

constexpr int kExitUsage = 1;  // CLI11 found it (src/cli/main.cpp)
constexpr int kExitInput = 2;  // InputError

const std::string kGoodScene = scene(kPlate + "," + kOpposite);

// A scene of one mesh shape reading FILE from the scene's folder.
std::string meshScene(const std::string& file, const std::string& extra = "") {
  return scene(R"({"type": "mesh", "name": "part", "file": ")" + file +
               R"(", "reflectance": [0.5, 0.5, 0.5])" + extra + "}");
}

std::string sphere(const std::string& center, const std::string& radius,
                   const std::string& colours) {
  return scene(R"({"type": "sphere", "center": )" + center + R"(, "radius": )" + radius + ", " +
               colours + "}");
}

template <typename T>
void append(std::string& bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes.append(raw, sizeof(T));
}

// Binary STL, one triangle whose vertex `nanAt` (0..2) has a NaN x.
std::string binaryStlWithNan(int nanAt) {
  std::string bytes(80, 'x');  // header (not "solid")
  append<std::uint32_t>(bytes, 1);
  for (float n : {0.0F, 0.0F, 1.0F}) append(bytes, n);
  const float v[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int k = 0; k < 3; ++k) {
    append(bytes, k == nanAt ? std::numeric_limits<float>::quiet_NaN() : v[k][0]);
    append(bytes, v[k][1]);
    append(bytes, v[k][2]);
  }
  append<std::uint16_t>(bytes, 0);
  return bytes;
}

// Binary little-endian PLY, one triangle, the third vertex's x = `x3`.
std::string binaryPly(float x3) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (float c : {0.0F, 0.0F, 0.0F, 1.0F, 0.0F, 0.0F, x3, 1.0F, 0.0F}) append(bytes, c);
  append<std::uint8_t>(bytes, 3);
  for (std::int32_t i : {0, 1, 2}) append(bytes, i);
  return bytes;
}

struct BadInput {
  const char* name;
  std::string command = "solve";  // or "scene"
  std::string sceneText = kGoodScene;
  // Files beside the scene (name, bytes); a name ending in '/' is a folder
  std::vector<std::pair<std::string, std::string>> files = {};
  // After --scene bad.json (unless it has its own --scene); "{dir}" is the
  // test's folder. Without --out, the outputs
  // {dir}/out.csv, out.json and out.ply (solve) or out.ply (scene) are added.
  std::string args = "--n 100 --iterations 1";
  int exitCode = kExitInput;
  std::vector<std::string> expected = {};  // pieces of the message; "bad.json" is the scene
};

std::string replaceDir(std::string text, const std::string& dir) {
  for (std::size_t at; (at = text.find("{dir}")) != std::string::npos;) text.replace(at, 5, dir);
  return text;
}

// What gtest prints for a case: its name and arguments, not a hex dump.
void PrintTo(const BadInput& b, std::ostream* os) {
  *os << b.name << ": " << b.command << " " << b.args;
}

class CliBadInput : public Cli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliBadInput, OneMessageExitCodeNoOutput) {
  const BadInput& b = GetParam();
  const fs::path file = write("bad.json", b.sceneText);
  for (const auto& [name, bytes] : b.files) {
    if (name.back() == '/') {
      fs::create_directories(dir_ / name);
    } else {
      write(name, bytes);
    }
  }
  std::string args = replaceDir(b.args, dir_.string());
  if (args.find("--out") == std::string::npos) {
    args += b.command == "solve" ? " --out {dir}/out.csv --metrics {dir}/out.json --ply {dir}/out.ply"
                                 : " --out {dir}/out.ply";
    args = replaceDir(args, dir_.string());
  }
  const std::string sceneArg = args.find("--scene") == std::string::npos
                                   ? " --scene " + file.string() + " "
                                   : " ";
  const RunResult r = run(b.command + sceneArg + args);

  EXPECT_EQ(r.exitCode, b.exitCode) << "stderr: " << r.err;
  const std::string firstLine = r.err.substr(0, r.err.find('\n'));
  RecordProperty("message", firstLine);  // in --gtest_output=json, for review
  for (const std::string& part : b.expected) {
    EXPECT_NE(firstLine.find(part), std::string::npos)
        << "missing: " << part << "\nstderr: " << r.err;
  }
  if (b.exitCode == kExitInput) {
    // One line, ours (CLI11 adds "Run with --help" to its own)
    EXPECT_EQ(r.err.rfind("radfmm: error: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line:\n" << r.err;
  }
  for (const char* output : {"out.csv", "out.json", "out.ply", "s.obj"}) {
    EXPECT_FALSE(fs::exists(dir_ / output)) << output;
  }
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

constexpr const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

INSTANTIATE_TEST_SUITE_P(
    Inputs, CliBadInput,
    ::testing::Values(
        // Malformed, truncated and empty JSON: the line, column and path
        BadInput{.name = "MalformedJson",
                 .sceneText = R"({"format": "radfmm-scene", "version": 1, "shapes": [}]})",
                 .expected = {"bad.json: shapes[0]: invalid JSON", "line 1, column 53"}},
        BadInput{.name = "TruncatedJson",
                 .sceneText = kGoodScene.substr(0, kGoodScene.size() / 2),
                 .expected = {"bad.json: shapes[0]", "invalid JSON", "unexpected end of input"}},
        BadInput{.name = "EmptyFile", .sceneText = "", .expected = {"bad.json: invalid JSON"}},
        // Wrong types
        BadInput{.name = "WrongTypeString",
                 .sceneText = sphere("[0, 0, 0]", "\"1\"", R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].radius: expected a number, got the string "
                              "\"1\""}},
        BadInput{.name = "WrongTypeArraySize",
                 .sceneText = sphere("[0, 0]", "1", R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].center: expected an array of 3, got an array "
                              "of 2"}},
        BadInput{.name = "WrongTypeRoot",
                 .sceneText = "[1, 2]",
                 .expected = {"bad.json: expected a scene object"}},
        BadInput{.name = "WrongTypeShapes",
                 .sceneText = R"({"format": "radfmm-scene", "version": 1, "shapes": {}})",
                 .expected = {"bad.json: shapes: expected an array, got an object"}},
        // Unknown keys and names, with the nearest valid one
        BadInput{.name = "UnknownKey",
                 .sceneText = scene(R"({"type": "sphere", "center": [0, 0, 0], "radious": 1,
                                        "reflectance": [0.5, 0.5, 0.5]})"),
                 .expected = {"bad.json: shapes[0]: unknown key 'radious' (did you mean "
                              "'radius'?)"}},
        BadInput{.name = "UnknownTopLevelKey",
                 .sceneText = R"({"format": "radfmm-scene", "version": 1, "shape": []})",
                 .expected = {"bad.json: unknown key 'shape' (did you mean 'shapes'?)"}},
        BadInput{.name = "UnknownShapeType",
                 .sceneText = scene(R"({"type": "spere", "reflectance": [0.5, 0.5, 0.5]})"),
                 .expected = {"bad.json: shapes[0].type: unknown shape type 'spere' (did you "
                              "mean 'sphere'?)"}},
        BadInput{.name = "DuplicateKey",
                 .sceneText = sphere("[0, 0, 0]", "1, \"radius\": 2",
                                     R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].radius: duplicate key 'radius'"}},
        BadInput{.name = "MissingKey",
                 .sceneText = scene(R"({"type": "sphere", "center": [0, 0, 0], "radius": 1})"),
                 .expected = {"bad.json: shapes[0]: missing required key 'reflectance'"}},
        // Scene and mesh files missing or unreadable
        BadInput{.name = "MissingSceneFile",
                 .args = "--n 100 --iterations 1 --scene {dir}/nowhere.json",
                 .exitCode = kExitUsage,
                 .expected = {"--scene", "nowhere.json"}},
        BadInput{.name = "MissingMesh",
                 .sceneText = meshScene("nowhere.obj"),
                 .expected = {"bad.json: shapes[0].file: mesh file", "nowhere.obj' does not "
                                                                     "exist"}},
        BadInput{.name = "MeshIsAFolder",
                 .sceneText = meshScene("folder.obj"),
                 .files = {{"folder.obj/", ""}},
                 .expected = {"bad.json: shapes[0].file", "folder.obj' is not a regular file"}},
        BadInput{.name = "MeshUnsupportedFormat",
                 .sceneText = meshScene("part.3ds"),
                 .files = {{"part.3ds", kTriangleObj}},
                 .expected = {"bad.json: shapes[0].file", "unsupported mesh format '.3ds'"}},
        BadInput{.name = "MeshNotAnOffFile",
                 .sceneText = meshScene("part.off"),
                 .files = {{"part.off", "this is not an OFF file\n"}},
                 .expected = {"bad.json: shapes[0].file", "part.off': an OFF file starts with"}},
        BadInput{.name = "MeshNotAnStlFile",
                 .sceneText = meshScene("part.stl"),
                 .files = {{"part.stl", "garbage"}},
                 .expected = {"bad.json: shapes[0].file", "part.stl': neither ASCII STL"}},
        BadInput{.name = "MeshTruncatedBinaryPly",
                 .sceneText = meshScene("part.ply"),
                 .files = {{"part.ply", binaryPly(0.0F).substr(0, 180)}},
                 .expected = {"bad.json: shapes[0].file", "part.ply': the PLY header declares "
                                                          "more elements than"}},
        BadInput{.name = "MeshAbsurdCount",
                 .sceneText = meshScene("part.off"),
                 .files = {{"part.off", "OFF\n999999999 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"}},
                 .expected = {"bad.json: shapes[0].file", "declares 999999999 vertices"}},
        BadInput{.name = "MeshFaceIndexOutOfRange",
                 .sceneText = meshScene("part.obj"),
                 .files = {{"part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n"}},
                 .expected = {"bad.json: shapes[0].file",
                              "part.obj': line 5: vertex index 9 is out of range (3 vertices so far)"}},
        BadInput{.name = "MeshTwoSidedTriangle",  // refinement split it into four faces on an edge
                 .sceneText = meshScene("part.obj"),
                 .files = {{"part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n"}},
                 .args = "--n 8 --iterations 1",
                 .expected = {"bad.json: shapes[0].file",
                              "part.obj': triangles 0 and 1 have the same three vertices"}},
        BadInput{.name = "MeshWithoutFaces",
                 .sceneText = meshScene("part.obj"),
                 .files = {{"part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"}},
                 .expected = {"bad.json: shapes[0].file", "part.obj' has no faces"}},
        // NaN and Inf: JSON has neither literal, 1e999 overflows; meshes
        BadInput{.name = "JsonNumberOverflows",
                 .sceneText = sphere("[0, 1e999, 0]", "1", R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].center[1]: number overflow parsing '1e999': "
                              "not a finite number"}},
        BadInput{.name = "JsonNaNLiteral",
                 .sceneText = sphere("[0, 0, 0]", "NaN", R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].radius: invalid JSON"}},
        BadInput{.name = "JsonNaNString",
                 .sceneText = sphere("[\"NaN\", 0, 0]", "1", R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].center[0]: expected a number, got the string "
                              "\"NaN\""}},
        BadInput{.name = "MeshObjNaN",
                 .sceneText = meshScene("part.obj"),
                 .files = {{"part.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nv 1 1 0\nf 1 3 4\n"}},
                 .expected = {"bad.json: shapes[0].file",
                              "part.obj': line 2: coordinate 'nan' is not a finite decimal "
                              "number"}},
        BadInput{.name = "MeshOffInf",
                 .sceneText = meshScene("part.off"),
                 .files = {{"part.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n-inf 1 0\n3 0 1 2\n"}},
                 .expected = {"part.off': line 5: coordinate '-inf' is not a finite"}},
        BadInput{.name = "MeshPlyBeyondFloat",
                 .sceneText = meshScene("part.ply"),
                 .files = {{"part.ply",
                            "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
                            "property double y\nproperty double z\nelement face 1\n"
                            "property list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n1e39 1 0\n3 0 1 2\n"}},
                 .expected = {"part.ply': line 12: coordinate '1e39' is beyond the float range"}},
        BadInput{.name = "MeshAsciiStlNaN",
                 .sceneText = meshScene("part.stl"),
                 .files = {{"part.stl",
                            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                            "vertex 1 0 0\nvertex NaN 1 0\nendloop\nendfacet\nendsolid t\n"}},
                 .expected = {"part.stl': line 6: coordinate 'NaN' is not a finite"}},
        BadInput{.name = "MeshBinaryStlNaN",
                 .sceneText = meshScene("part.stl"),
                 .files = {{"part.stl", binaryStlWithNan(2)}},
                 .expected = {"part.stl': binary STL triangle 0: vertex 2 is not finite"}},
        BadInput{.name = "MeshBinaryPlyInf",
                 .sceneText = meshScene("part.ply"),
                 .files = {{"part.ply", binaryPly(std::numeric_limits<float>::infinity())}},
                 .expected = {"bad.json: shapes[0].file", "part.ply': vertex 2 is not finite"}},
        BadInput{.name = "MeshTransformOverflows",
                 .sceneText = meshScene("part.obj",
                                        R"(, "transform": [1e300, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0])"),
                 .files = {{"part.obj", "v 0 0 0\nv 1e10 0 0\nv 0 1 0\nf 1 2 3\n"}},
                 .expected = {"part.obj': vertex 1 is not finite"}},
        BadInput{.name = "GeneratedGeometryOverflows",  // finite in the file, not when meshed
                 .sceneText = sphere("[0, 0, 0]", "1e300", R"("reflectance": [0.5, 0.5, 0.5])"),
                 .expected = {"bad.json: shape 'sphere#0': triangle 0 has a non-finite vertex"}},
        // Reflectance outside [0, 1), negative emission
        BadInput{.name = "ReflectanceOne",
                 .sceneText = sphere("[0, 0, 0]", "1", R"("reflectance": [0.5, 1.0, 0.5])"),
                 .expected = {"bad.json: shapes[0].reflectance[1]: reflectance must be in [0, 1), "
                              "got 1"}},
        BadInput{.name = "ReflectanceNegative",
                 .sceneText = sphere("[0, 0, 0]", "1", R"("reflectance": [-0.1, 0.5, 0.5])"),
                 .expected = {"bad.json: shapes[0].reflectance[0]: reflectance must be in [0, 1), "
                              "got -0.1"}},
        BadInput{.name = "NegativeEmission",
                 .sceneText = sphere("[0, 0, 0]", "1",
                                     R"("reflectance": [0.5, 0.5, 0.5], "emission": [1, -1, 1])"),
                 .expected = {"bad.json: shapes[0].emission[1]: emission must be >= 0, got -1"}},
        // N: non-positive, absurd (refused before the scene is even read), not a number
        BadInput{.name = "NZero", .args = "--n 0 --iterations 1",
                 .expected = {"--n must be positive, got 0"}},
        BadInput{.name = "NNegative", .args = "--n -5 --iterations 1",
                 .expected = {"--n must be positive, got -5"}},
        BadInput{.name = "NAbsurd",
                 .sceneText = "not even JSON",
                 .args = "--n 900000000000 --iterations 1",
                 .expected = {"--n 900000000000: needs about", "GiB of memory"}},
        BadInput{.name = "NAbsurdScene", .command = "scene",
                 .args = "--n 900000000000",
                 .expected = {"--n 900000000000: needs about"}},
        BadInput{.name = "NNotANumber", .args = "--n many --iterations 1", .exitCode = kExitUsage,
                 .expected = {"--n", "many"}},
        // Unknown method and strategy names
        BadInput{.name = "UnknownMethod", .args = "--n 100 --iterations 1 --method fastest",
                 .expected = {"--method: 'fastest' is not one of direct, pre-fmm-s"}},
        BadInput{.name = "UnknownPrecision", .args = "--n 100 --iterations 1 --precision half",
                 .expected = {"--precision: 'half' is not one of float, double"}},
        BadInput{.name = "UnknownFormFactor", .args = "--n 100 --iterations 1 --form-factor exact",
                 .expected = {"--form-factor: 'exact' is not one of"}},
        BadInput{.name = "UnknownSProxy",
                 .args = "--n 100 --iterations 1 --method slfmm --s-proxy cube",
                 .expected = {"--s-proxy: 'cube' is not one of icosa, subset"}},
        BadInput{.name = "UnknownSCheck",
                 .args = "--n 100 --iterations 1 --method slfmm --s-check cube",
                 .expected = {"--s-check: 'cube' is not one of"}},
        BadInput{.name = "UnknownRProxy",
                 .args = "--n 100 --iterations 1 --method slfmm --r-proxy subset",
                 .expected = {"--r-proxy: 'subset' is not one of icosa"}},
        BadInput{.name = "UnknownRCheck",
                 .args = "--n 100 --iterations 1 --method slfmm --r-check cube",
                 .expected = {"--r-check: 'cube' is not one of"}},
        BadInput{.name = "ZeroProxies", .args = "--n 100 --iterations 1 --method slfmm --proxies 0",
                 .expected = {"--proxies: 0 is not a positive count"}},
        BadInput{.name = "NegativeRadius",
                 .args = "--n 100 --iterations 1 --method slfmm --radius -1",
                 .expected = {"--radius: -1 is not a positive"}},
        BadInput{.name = "NegativeBoxes", .args = "--n 100 --iterations 1 --method slfmm --boxes -2",
                 .expected = {"--boxes must be >= 1"}},
        BadInput{.name = "CutoffOne",
                 .args = "--n 100 --iterations 1 --method slfmm --fit-cutoff 1",
                 .expected = {"--fit-cutoff must be in [0, 1)"}},
        // Contradicting options
        BadInput{.name = "IterationsAndTol", .args = "--n 100 --iterations 1 --tol 1e-3",
                 .exitCode = kExitUsage, .expected = {"--iterations excludes --tol"}},
        BadInput{.name = "IterationsAndMaxIterations",
                 .args = "--n 100 --iterations 1 --max-iterations 5", .exitCode = kExitUsage,
                 .expected = {"--iterations excludes --max-iterations"}},
        BadInput{.name = "BoxOptionWithDirect",
                 .args = "--n 100 --iterations 1 --method direct --boxes 4",
                 .expected = {"--boxes applies to the box methods", "not to --method direct"}},
        BadInput{.name = "MlfmmLeafSizeZero",
                 .args = "--n 100 --iterations 1 --method mlfmm --leaf-size 0",
                 .expected = {"--leaf-size 0: must be an integer >= 1"}},
        BadInput{.name = "MlfmmLeafSizeNotInteger",
                 .args = "--n 100 --iterations 1 --method mlfmm --leaf-size 2.5",
                 .expected = {"--leaf-size 2.5: must be an integer"}},
        BadInput{.name = "MlfmmOrderTooLarge",
                 .args = "--n 100 --iterations 1 --method mlfmm --order 11",
                 .expected = {"--order 11: must be an integer in [1, 10]"}},
        BadInput{.name = "MlfmmThetaOutOfRange",
                 .args = "--n 100 --iterations 1 --method mlfmm --theta 1",
                 .expected = {"--theta 1: must be in (0, 1)"}},
        BadInput{.name = "MlfmmUnknownMixedOrder",
                 .args = "--n 100 --iterations 1 --method mlfmm --mixed-order depth",
                 .expected = {"--mixed-order: 'depth' is not one of breadth-first, saved-work"}},
        BadInput{.name = "MixedOrderWithoutBudget",
                 .args = "--n 100 --iterations 1 --method mlfmm --mixed-tol 0 --mixed-order saved-work",
                 .expected = {"--mixed-order applies to a mixed-pair budget, --mixed-tol > 0"}},
        BadInput{.name = "MixedOrderWithDirect",
                 .args = "--n 100 --iterations 1 --method direct --mixed-order saved-work",
                 .expected = {"--mixed-order applies to --method mlfmm, not to --method direct"}},
        BadInput{.name = "MlfmmUnknownM2l",
                 .args = "--n 100 --iterations 1 --method mlfmm --m2l dense",
                 .expected = {"--m2l: 'dense' is not one of on-the-fly, per-offset"}},
        BadInput{.name = "M2lTolOutOfRange",
                 .args = "--n 100 --iterations 1 --method mlfmm --m2l per-offset --m2l-tol 0",
                 .expected = {"--m2l-tol 0: must be in (0, 1)"}},
        BadInput{.name = "M2lTolWithoutPerOffset",
                 .args = "--n 100 --iterations 1 --method mlfmm --m2l on-the-fly --m2l-tol 1e-6",
                 .expected = {"--m2l-tol applies to --m2l per-offset, not to --m2l on-the-fly"}},
        BadInput{.name = "M2lWithDirect",
                 .args = "--n 100 --iterations 1 --method direct --m2l per-offset",
                 .expected = {"--m2l applies to --method mlfmm, not to --method direct"}},
        BadInput{.name = "LeafSizeWithSlfmm",
                 .args = "--n 100 --iterations 1 --method slfmm --leaf-size 8",
                 .expected = {"--leaf-size applies to --method mlfmm, not to --method slfmm"}},
        BadInput{.name = "PolygonThresholdWithPointRule",
                 .args = "--n 100 --iterations 1 --form-factor point --polygon-threshold 2",
                 .expected = {"--polygon-threshold applies to --form-factor polygon, not point"}},
        BadInput{.name = "NearTolWithPointRule",
                 .args = "--n 100 --iterations 1 --form-factor point --near-tol 1e-3",
                 .expected = {"--near-tol applies to --form-factor polygon, not point"}},
        BadInput{.name = "NearTolZero", .args = "--n 100 --iterations 1 --near-tol 0",
                 .expected = {"--near-tol must be in (0, 1), got 0"}},
        BadInput{.name = "NearTolOne", .args = "--n 100 --iterations 1 --near-tol 1",
                 .expected = {"--near-tol must be in (0, 1), got 1"}},
        BadInput{.name = "NearTolAndThreshold",
                 .args = "--n 100 --iterations 1 --near-tol 1e-3 --polygon-threshold 4",
                 .expected = {"--near-tol and --polygon-threshold are two rules"}},
        BadInput{.name = "FarRuleUnknown", .args = "--n 100 --iterations 1 --far-rule quadratic",
                 .expected = {"--far-rule: 'quadratic' is not one of point, moment"}},
        BadInput{.name = "FarRuleWithPointRule",
                 .args = "--n 100 --iterations 1 --form-factor point --far-rule moment",
                 .expected = {"--far-rule applies to --form-factor polygon, not point"}},
        BadInput{.name = "FarRuleMomentWithThreshold",
                 .args = "--n 100 --iterations 1 --far-rule moment --polygon-threshold 4",
                 .expected = {"--far-rule moment applies to the --near-tol rule, not --polygon-threshold"}},
        BadInput{.name = "FarRuleMomentWithoutBand",
                 .args = "--n 100 --iterations 1 --far-rule moment --near-tol 0.5",
                 .expected = {"--far-rule moment: --near-tol 0.5 leaves no quadrature band"}},
        BadInput{.name = "FarRuleMomentWithSlfmm",
                 .args = "--n 100 --iterations 1 --far-rule moment --method slfmm",
                 .expected = {"--far-rule moment: --method slfmm does not carry the moment rule"}},
        BadInput{.name = "FarRuleMomentWithVisibility",
                 .args = "--n 100 --iterations 1 --far-rule moment --visibility rays",
                 .expected = {"--far-rule moment is not modelled with visibility"}},
        BadInput{.name = "BandUnknown", .args = "--n 100 --iterations 1 --method mlfmm --band fast",
                 .expected = {"--band 'fast': must be carry or sum"}},
        BadInput{.name = "BandWithDirect", .args = "--n 100 --iterations 1 --band sum",
                 .expected = {"--band applies to --method mlfmm, not to --method direct"}},
        BadInput{.name = "BandWithPointRule",
                 .args = "--n 100 --iterations 1 --method mlfmm --form-factor point --band sum",
                 .expected = {"--band applies to --form-factor polygon, not point"}},
        BadInput{.name = "BandWithMomentRule",
                 .args = "--n 100 --iterations 1 --method mlfmm --far-rule moment --band carry",
                 .expected = {"--band applies to the --near-tol rule's band under --far-rule point"}},
        BadInput{.name = "BandWithThreshold",
                 .args = "--n 100 --iterations 1 --method mlfmm --polygon-threshold 4 --band sum",
                 .expected = {"--band applies to the --near-tol rule's band under --far-rule point"}},
        BadInput{.name = "BandWithoutBand",
                 .args = "--n 100 --iterations 1 --method mlfmm --near-tol 0.5 --band carry",
                 .expected = {"--band: --near-tol 0.5 leaves no quadrature band to sum or carry"}},
        BadInput{.name = "BandCarryWithVisibility",
                 .args = "--n 100 --iterations 1 --method mlfmm --band carry --visibility rays",
                 .expected = {"--band carry is not modelled with visibility"}},
        BadInput{.name = "SameFileForTwoOutputs",
                 .args = "--n 100 --iterations 1 --out {dir}/out.csv --metrics {dir}/./out.csv",
                 .expected = {"--out and --metrics name the same file"}},
        // Outputs that cannot be written: refused before any work
        BadInput{.name = "OutputFolderMissing",
                 .args = "--n 100 --iterations 1 --out {dir}/none/out.csv",
                 .expected = {"--out", "none/out.csv: folder", "does not exist"}},
        BadInput{.name = "PlyOutputNotPly",
                 .args = "--n 100 --iterations 1 --out {dir}/out.csv --ply {dir}/s.obj",
                 .expected = {"--ply", "s.obj: the file is written as ply; use a .ply name"}},
        BadInput{.name = "SceneOutputNotPly", .command = "scene",
                 .args = "--n 100 --out {dir}/s.obj",
                 .expected = {"--out", "s.obj: the file is written as ply; use a .ply name"}}),
    [](const auto& info) { return std::string(info.param.name); });

// A mesh with polygons is triangulated, and the run says so.
TEST_F(Cli, PolygonMeshIsTriangulatedAndSaysSo) {
  write("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const fs::path file = write("s.json", meshScene("quad.obj"));
  const RunResult r = run("scene --scene " + file.string() + " --n 2 --out " +
                          (dir_ / "s.ply").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("note: shape 'part': triangulated 1 of the 1 faces of 'quad.obj'"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "s.ply"));
}

// A mesh file that opens but whose reading fails: a link to /proc/self/mem,
// a regular file whose first page (address 0) is never mapped, so read()
// fails with EIO, as a failing disk would; for root (CI) as for anyone. An
// ifstream once ended quietly there and passed on an empty file.
TEST_F(Cli, UnreadableMeshFile) {
  ASSERT_TRUE(fs::is_regular_file("/proc/self/mem")) << "needs Linux /proc";
  fs::create_symlink("/proc/self/mem", dir_ / "part.obj");
  const fs::path file = write("s.json", meshScene("part.obj"));
  const RunResult r = run("scene --scene " + file.string() + " --n 2 --out " +
                          (dir_ / "s.ply").string());
  EXPECT_EQ(r.exitCode, kExitInput);
  EXPECT_NE(r.err.find("shapes[0].file: mesh file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("part.obj' cannot be read: Input/output error"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s.ply"));
}

// Without read permission: root reads it anyway, so this case only exists
// for other users (the one above covers root).
TEST_F(Cli, MeshFileWithoutReadPermission) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can read a file without read permission";
  const fs::path mesh = write("part.obj", kTriangleObj);
  fs::permissions(mesh, fs::perms::none);
  const fs::path file = write("s.json", meshScene("part.obj"));
  const RunResult r = run("scene --scene " + file.string() + " --n 2 --out " +
                          (dir_ / "s.ply").string());
  EXPECT_EQ(r.exitCode, kExitInput);
  EXPECT_NE(r.err.find("part.obj' cannot be read: Permission denied"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s.ply"));
  fs::permissions(mesh, fs::perms::owner_all);
}

}  // namespace
