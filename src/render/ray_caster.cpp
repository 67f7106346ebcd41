#include "render/ray_caster.hpp"

#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <limits>
#include <stdexcept>

namespace radfmm {

namespace {

void throwOnError(RTCDevice device, const char* step) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) {
    throw std::runtime_error(
        fmt::format("Embree: {} failed (error {})", step, static_cast<int>(error)));
  }
}

}  // namespace

struct RayCaster::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster() : embree_(std::make_unique<Embree>()) {
  embree_->device = rtcNewDevice(nullptr);
  if (!embree_->device) throw std::runtime_error("Embree: cannot create a device");
  embree_->scene = rtcNewScene(embree_->device);
  // Watertight intersection: without it rays slip through shared edges of
  // a mesh now and then, one background-coloured pixel each.
  rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);
  throwOnError(embree_->device, "creating the scene");
}

RayCaster::~RayCaster() = default;

unsigned RayCaster::addMesh(const Vec3Field& vertices,
                            const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces) {
  if (committed_) throw std::logic_error("RayCaster::addMesh after commit");
  RTCDevice device = embree_->device;
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree pads the buffers it allocates for its vector loads.
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        static_cast<size_t>(vertices.rows())));
  auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                           RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                           static_cast<size_t>(faces.rows())));
  throwOnError(device, "allocating a mesh");
  for (Index i = 0; i < vertices.rows(); ++i) {
    for (int d = 0; d < 3; ++d) v[3 * i + d] = static_cast<float>(vertices(i, d));
  }
  for (Index i = 0; i < faces.rows(); ++i) {
    for (int d = 0; d < 3; ++d) {
      if (faces(i, d) < 0 || faces(i, d) >= vertices.rows()) {
        rtcReleaseGeometry(geometry);
        throw std::invalid_argument("RayCaster::addMesh: face index out of range");
      }
      f[3 * i + d] = static_cast<unsigned>(faces(i, d));
    }
  }
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(embree_->scene, geometry);
  rtcReleaseGeometry(geometry);
  throwOnError(device, "adding a mesh");
  return id;
}

void RayCaster::commit() {
  rtcCommitScene(embree_->scene);
  throwOnError(embree_->device, "building the scene");
  committed_ = true;
}

RayHit RayCaster::intersect(const Vec3& origin, const Vec3& direction) const {
  if (!committed_) throw std::logic_error("RayCaster::intersect before commit");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(embree_->scene, &context, &rh);
  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.geometry = rh.hit.geomID;
  hit.triangle = static_cast<Index>(rh.hit.primID);
  hit.distance = rh.ray.tfar;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return hit;
}

}  // namespace radfmm
