#include "scene/mesh_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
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

SceneMesh baseMesh(const MeshSpec& spec) {
  SceneMesh mesh;
  std::vector<OpenMesh::VertexHandle> vs;
  vs.reserve(static_cast<std::size_t>(spec.vertices.rows()));
  for (Index v = 0; v < spec.vertices.rows(); ++v) {
    vs.push_back(mesh.add_vertex(toPoint(spec.vertices.row(v).transpose())));
  }
  for (Index f = 0; f < spec.faces.rows(); ++f) {
    addTriangle(mesh, vs[spec.faces(f, 0)], vs[spec.faces(f, 1)], vs[spec.faces(f, 2)]);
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
    addTriangle(fine, v[0], ab, ca);
    addTriangle(fine, ab, v[1], bc);
    addTriangle(fine, ca, bc, v[2]);
    addTriangle(fine, ab, bc, ca);
  }
  return fine;
}

}  // namespace

MeshSpec readMeshFile(const std::filesystem::path& file, const Affine3x4& worldFromFile,
                      const std::string& where) {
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
  std::ifstream in(file, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!in.good() && !in.eof()) {
    fail(fmt::format("mesh file '{}' cannot be read", file.string()));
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
  OpenMesh::IO::Options options;
  bool read = false;
  {
    const SilentOpenMesh silent;
    read = OpenMesh::IO::read_mesh(poly, file.string(), options);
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
  if (static_cast<Index>(poly.n_faces()) < declared.faces) {
    fail(fmt::format(
        "mesh file '{}': OpenMesh added {} of the {} faces it declares (the others have fewer "
        "than 3 vertices, repeated vertices or vertex indices out of range)",
        file.string(), poly.n_faces(), declared.faces));
  }
  if (poly.n_faces() == 0) fail(fmt::format("mesh file '{}' has no faces", file.string()));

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
  // A fan of a non-manifold polygon can be refused where the polygon was not
  try {
    const SilentOpenMesh silent;
    baseMesh(spec);
  } catch (const std::logic_error&) {
    fail(fmt::format("mesh file '{}': its triangulation is not a manifold mesh", file.string()));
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
