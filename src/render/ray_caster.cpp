#include "render/ray_caster.hpp"

#include <limits>
#include <stdexcept>

namespace radfmm {

// Watertight intersection: without it rays slip through shared edges of a
// mesh now and then, one background-coloured pixel each.
RayCaster::RayCaster() : scene_(RTC_SCENE_FLAG_ROBUST) {}

RayHit RayCaster::intersect(const Vec3& origin, const Vec3& direction) const {
  if (!scene_.committed()) throw std::logic_error("RayCaster::intersect before commit");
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
  rtcIntersect1(scene_.handle(), &context, &rh);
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
