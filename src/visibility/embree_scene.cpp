#include "visibility/embree_scene.hpp"

#include <fmt/format.h>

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

EmbreeScene::EmbreeScene(int flags) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("Embree: cannot create a device");
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, static_cast<RTCSceneFlags>(flags));
  throwOnError(device_, "creating the scene");
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

unsigned EmbreeScene::addMesh(const Vec3Field& vertices,
                              const Eigen::Matrix<int, Eigen::Dynamic, 3>& faces) {
  if (committed_) throw std::logic_error("EmbreeScene::addMesh after commit");
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree pads the buffers it allocates for its vector loads.
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        static_cast<size_t>(vertices.rows())));
  auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                           RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                           static_cast<size_t>(faces.rows())));
  throwOnError(device_, "allocating a mesh");
  for (Index i = 0; i < vertices.rows(); ++i) {
    for (int d = 0; d < 3; ++d) v[3 * i + d] = static_cast<float>(vertices(i, d));
  }
  for (Index i = 0; i < faces.rows(); ++i) {
    for (int d = 0; d < 3; ++d) {
      if (faces(i, d) < 0 || faces(i, d) >= vertices.rows()) {
        rtcReleaseGeometry(geometry);
        throw std::invalid_argument("EmbreeScene::addMesh: face index out of range");
      }
      f[3 * i + d] = static_cast<unsigned>(faces(i, d));
    }
  }
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  throwOnError(device_, "adding a mesh");
  return id;
}

void EmbreeScene::commit() {
  rtcCommitScene(scene_);
  throwOnError(device_, "building the scene");
  committed_ = true;
}

}  // namespace radfmm
