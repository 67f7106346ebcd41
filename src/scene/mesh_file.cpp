#include "scene/mesh_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <vector>

#include <OpenMesh/Core/System/omstream.hh>

#include "core/error.hpp"
#include "scene/mesh_file_check.hpp"

namespace radfmm {

namespace {

constexpr std::array<const char*, 4> kMeshExtensions = {".obj", ".ply", ".off", ".stl"};

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// OpenMesh's readers report problems on stderr as they go ("ImporterT: Face
// contains invalid vertex index"); while one reads, they are silenced, so
// that the user sees one message, ours, which says the same with the file.
class SilentOpenMesh {
 public:
  SilentOpenMesh()
      : err_(::omerr().is_enabled()),
        log_(::omlog().is_enabled()),
        out_(::omout().is_enabled()) {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  }
  ~SilentOpenMesh() {
    ::omerr().flush();
    ::omlog().flush();
    ::omout().flush();
    if (err_) ::omerr().enable();
    if (log_) ::omlog().enable();
    if (out_) ::omout().enable();
  }
  SilentOpenMesh(const SilentOpenMesh&) = delete;
  SilentOpenMesh& operator=(const SilentOpenMesh&) = delete;

 private:
  bool err_, log_, out_;
};

// The file's bytes into `bytes`, or what stopped the reading (strerror):
// std::ifstream through istreambuf_iterator would end quietly at a read
// error (EIO) and hand on a truncated file.
std::string readWholeFile(const std::filesystem::path& file, std::string& bytes) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::strerror(errno);
  char buffer[1 << 16];
  std::string problem;
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got > 0) {
      bytes.append(buffer, static_cast<std::size_t>(got));
    } else if (got == 0) {
      break;
    } else if (errno != EINTR) {
      problem = std::strerror(errno);
      break;
    }
  }
  ::close(fd);
  return problem;
}

// Adds triangle (a, b, c); where OpenMesh refuses it (a third face on an
// edge, opposite windings across an edge, a non-manifold corner) it is added
// on copies of its three vertices, as OpenMesh's own importer does: radiosity
// needs no connectivity, only the triangles, so a non-manifold mesh is a set
// of separate triangles there, and each still refines by its own splits.
void addSoupTriangle(SceneMesh& mesh, OpenMesh::VertexHandle a, OpenMesh::VertexHandle b,
                     OpenMesh::VertexHandle c) {
  if (mesh.add_face(a, b, c).is_valid()) return;
  addTriangle(mesh, mesh.add_vertex(mesh.point(a)), mesh.add_vertex(mesh.point(b)),
              mesh.add_vertex(mesh.point(c)));
}

SceneMesh baseMesh(const MeshSpec& spec) {
  SceneMesh mesh;
  std::vector<OpenMesh::VertexHandle> vs;
  vs.reserve(static_cast<std::size_t>(spec.vertices.rows()));
  for (Index v = 0; v < spec.vertices.rows(); ++v) {
    vs.push_back(mesh.add_vertex(toPoint(spec.vertices.row(v).transpose())));
  }
  for (Index f = 0; f < spec.faces.rows(); ++f) {
    addSoupTriangle(mesh, vs[spec.faces(f, 0)], vs[spec.faces(f, 1)], vs[spec.faces(f, 2)]);
  }
  return mesh;
}

// One round of 1-to-4 midpoint splits, in face order.
SceneMesh splitOnce(const SceneMesh& coarse) {
  SceneMesh fine;
  for (const auto v : coarse.vertices()) fine.add_vertex(coarse.point(v));
  // Fine vertex at each coarse edge's midpoint, made when first needed
  std::vector<OpenMesh::VertexHandle> midpointOf(coarse.n_edges());
  const auto midpoint = [&](OpenMesh::VertexHandle a, OpenMesh::VertexHandle b) {
    const auto edge = coarse.edge_handle(coarse.find_halfedge(a, b));
    OpenMesh::VertexHandle& m = midpointOf[static_cast<std::size_t>(edge.idx())];
    if (!m.is_valid()) m = fine.add_vertex(0.5 * (coarse.point(a) + coarse.point(b)));
    return m;
  };
  for (const auto face : coarse.faces()) {
    std::array<OpenMesh::VertexHandle, 3> v;
    int k = 0;
    for (const auto fv : face.vertices()) v[k++] = fv;
    const auto ab = midpoint(v[0], v[1]), bc = midpoint(v[1], v[2]), ca = midpoint(v[2], v[0]);
    // Vertex handles are equal in both meshes: fine copied coarse's in order
    addSoupTriangle(fine, v[0], ab, ca);
    addSoupTriangle(fine, ab, v[1], bc);
    addSoupTriangle(fine, ca, bc, v[2]);
    addSoupTriangle(fine, ab, bc, ca);
  }
  return fine;
}

}  // namespace

MeshSpec readMeshFile(const std::filesystem::path& file, const Affine3x4& worldFromFile,
                      const std::string& where, const MeshReadOptions& options) {
  const auto fail = [&](const std::string& problem) {
    throw InputError(fmt::format("{}: {}", where, problem));
  };
  // Check what OpenMesh would only report on stderr
  const std::string ext = lowercase(file.extension().string());
  if (std::find(kMeshExtensions.begin(), kMeshExtensions.end(), ext) == kMeshExtensions.end()) {
    fail(fmt::format("'{}': unsupported mesh format '{}' (use .obj, .ply, .off or .stl)",
                     file.string(), ext));
  }
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    fail(fmt::format("mesh file '{}' does not exist", file.string()));
  }
  if (!std::filesystem::is_regular_file(file, ec)) {
    fail(fmt::format("mesh file '{}' is not a regular file", file.string()));
  }
  std::string bytes;
  if (const std::string problem = readWholeFile(file, bytes); !problem.empty()) {
    fail(fmt::format("mesh file '{}' cannot be read: {}", file.string(), problem));
  }

  // What OpenMesh would skip silently or allocate blindly (mesh_file_check.hpp)
  DeclaredMeshCounts declared;
  try {
    declared = checkMeshFileBytes(bytes, ext.substr(1));
  } catch (const InputError& e) {
    fail(fmt::format("mesh file '{}': {}", file.string(), e.what()));
  }
  for (const std::string& name : declared.materialFiles) {
    const std::filesystem::path material = file.parent_path() / name;
    if (std::filesystem::exists(material, ec) && !std::filesystem::is_regular_file(material, ec)) {
      fail(fmt::format("mesh file '{}': mtllib '{}' is not a regular file", file.string(), name));
    }
  }
  ScenePolyMesh poly;
  OpenMesh::IO::Options readOptions;
  bool read = false;
  {
    const SilentOpenMesh silent;
    read = OpenMesh::IO::read_mesh(poly, file.string(), readOptions);
  }
  if (!read) {
    fail(fmt::format("mesh file '{}' could not be read as {}", file.string(), ext.substr(1)));
  }
  // OpenMesh may add vertices (it splits non-manifold corners) but never
  // drops one or a face without a reason we would want to hear
  if (declared.vertices && static_cast<Index>(poly.n_vertices()) < *declared.vertices) {
    fail(fmt::format("mesh file '{}': OpenMesh read {} of the {} vertices it declares",
                     file.string(), poly.n_vertices(), *declared.vertices));
  }
  // Out-of-range indices and short faces are refused before reading
  // (mesh_file_check.hpp), so a face OpenMesh did not add has a repeated
  // vertex (STL: two corners at one position, which its reader merges):
  // zero area, dropped below with the other degenerate ones
  const Index repeatedVertexFaces =
      std::max<Index>(0, declared.faces - static_cast<Index>(poly.n_faces()));
  if (poly.n_faces() == 0 && repeatedVertexFaces == 0) {
    fail(fmt::format("mesh file '{}' has no faces", file.string()));
  }

  // Map the vertices to world coordinates
  MeshSpec spec;
  spec.file = file;
  spec.fileFaces = static_cast<Index>(poly.n_faces());
  const Eigen::Matrix3d linear = worldFromFile.leftCols<3>();
  const bool mirrored = linear.determinant() < 0.0;
  spec.vertices.resize(static_cast<Index>(poly.n_vertices()), 3);
  for (const auto v : poly.vertices()) {
    const Vec3 p = linear * toVec3(poly.point(v)) + worldFromFile.col(3);
    if (!p.allFinite())
      fail(fmt::format("mesh file '{}': vertex {} is not finite", file.string(), v.idx()));
    spec.vertices.row(v.idx()) = p.transpose();
  }

  // Triangulate polygons as fans from their first vertex
  std::vector<std::array<int, 3>> triangles;
  for (const auto face : poly.faces()) {
    std::vector<int> ring;
    for (const auto fv : face.vertices()) ring.push_back(fv.idx());
    if (ring.size() > 3) ++spec.polygonsTriangulated;
    for (std::size_t k = 1; k + 1 < ring.size(); ++k) {
      triangles.push_back(mirrored ? std::array{ring[0], ring[k + 1], ring[k]}
                                   : std::array{ring[0], ring[k], ring[k + 1]});
    }
  }
  // Zero-area triangles (collinear or repeated corners) have no normal and
  // receive nothing: dropped and counted, or refused with "strict"
  const auto zeroArea = [&](const std::array<int, 3>& t) {
    const Vec3 a = spec.vertices.row(t[0]).transpose(), b = spec.vertices.row(t[1]).transpose(),
               c = spec.vertices.row(t[2]).transpose();
    const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(),
                                     (a - c).squaredNorm()});
    // The same relative test as makePatches' (patches.hpp): area against
    // the longest edge squared
    return !((b - a).cross(c - a).norm() > kMeshDegenerateRelativeArea * longest);
  };
  std::vector<std::size_t> degenerate;
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    if (zeroArea(triangles[f])) degenerate.push_back(f);
  }
  if (options.strict && (!degenerate.empty() || repeatedVertexFaces > 0)) {
    fail(degenerate.empty()
             ? fmt::format("mesh file '{}': {} of its {} faces have a repeated vertex (zero "
                           "area; \"strict\": true refuses them)",
                           file.string(), repeatedVertexFaces, declared.faces)
             : fmt::format("mesh file '{}': triangle {} has zero area ({} such; \"strict\": "
                           "true refuses them)",
                           file.string(), degenerate.front(), degenerate.size()));
  }
  for (auto it = degenerate.rbegin(); it != degenerate.rend(); ++it) {
    triangles.erase(triangles.begin() + static_cast<std::ptrdiff_t>(*it));
  }
  spec.degenerateDropped = static_cast<Index>(degenerate.size()) + repeatedVertexFaces;
  if (triangles.empty()) {
    fail(fmt::format("mesh file '{}' has no triangle of non-zero area", file.string()));
  }
  spec.faces.resize(static_cast<Index>(triangles.size()), 3);
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) spec.faces(static_cast<Index>(f), k) = triangles[f][k];
  }

  // What refinement could not split (found by fuzz/): two triangles on the
  // same three vertices (a two-sided sheet) have coincident children, four
  // on one inner edge, which OpenMesh refuses
  std::map<std::array<int, 3>, std::size_t> triangleOf;
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    std::array<int, 3> corners = triangles[f];
    std::sort(corners.begin(), corners.end());
    const auto [it, added] = triangleOf.emplace(corners, f);
    if (!added) {
      fail(fmt::format("mesh file '{}': triangles {} and {} have the same three vertices (for a "
                       "two-sided sheet, give each side as its own mesh shape)",
                       file.string(), it->second, f));
    }
  }
  return spec;
}

double meshArea(const MeshSpec& mesh) {
  double area = 0.0;
  for (Index f = 0; f < mesh.faces.rows(); ++f) {
    const Vec3 a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    const Vec3 b = mesh.vertices.row(mesh.faces(f, 1)).transpose();
    const Vec3 c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

SceneMesh refineMesh(const MeshSpec& mesh, int splits) {
  SceneMesh current = baseMesh(mesh);
  for (int s = 0; s < splits; ++s) current = splitOnce(current);
  return current;
}

}  // namespace radfmm
