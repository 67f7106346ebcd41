#include "visibility/occlusion_scene.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace radfmm {

namespace {

// Embree's intersect context, extended with the batch being traced: the
// filter finds a ray's query by the ray id (its index in the batch).
struct ExclusionContext {
  RTCIntersectContext base;
  const SegmentQuery* queries = nullptr;
};

// Rejects hits on a query's own two triangles.
void excludeEnds(const RTCFilterFunctionNArguments* args) {
  const auto* context = reinterpret_cast<const ExclusionContext*>(args->context);
  for (unsigned k = 0; k < args->N; ++k) {
    if (args->valid[k] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, k);
    const SegmentQuery& q = context->queries[RTCRayN_id(args->ray, args->N, k)];
    if (prim == q.from || prim == q.to) args->valid[k] = 0;
  }
}

void initContext(ExclusionContext& context, const SegmentQuery* queries) {
  rtcInitIntersectContext(&context.base);
  context.base.filter = excludeEnds;
  context.queries = queries;
}

void setRay(RTCRay& ray, const SegmentQuery& q, unsigned id) {
  ray.org_x = q.a[0];
  ray.org_y = q.a[1];
  ray.org_z = q.a[2];
  ray.dir_x = q.b[0] - q.a[0];
  ray.dir_y = q.b[1] - q.a[1];
  ray.dir_z = q.b[2] - q.a[2];
  ray.tnear = kSegmentEnds;
  ray.tfar = 1.0f - kSegmentEnds;
  ray.time = 0.0f;
  ray.mask = std::numeric_limits<unsigned>::max();
  ray.id = id;
  ray.flags = 0;
}

// Packets of W rays (RTCRay8, RTCRay16): structure of arrays.
template <int W, typename Packet, typename Occluded>
void tracePackets(RTCScene scene, std::span<const SegmentQuery> queries,
                  std::span<std::uint8_t> out, Occluded occludedW) {
  for (std::size_t k0 = 0; k0 < queries.size(); k0 += W) {
    const std::size_t count = std::min<std::size_t>(W, queries.size() - k0);
    ExclusionContext context;
    initContext(context, queries.data() + k0);
    alignas(64) Packet p;
    alignas(64) int valid[W];
    for (int k = 0; k < W; ++k) {
      valid[k] = static_cast<std::size_t>(k) < count ? -1 : 0;
      const SegmentQuery& q = queries[k0 + std::min<std::size_t>(k, count - 1)];
      p.org_x[k] = q.a[0];
      p.org_y[k] = q.a[1];
      p.org_z[k] = q.a[2];
      p.dir_x[k] = q.b[0] - q.a[0];
      p.dir_y[k] = q.b[1] - q.a[1];
      p.dir_z[k] = q.b[2] - q.a[2];
      p.tnear[k] = kSegmentEnds;
      p.tfar[k] = 1.0f - kSegmentEnds;
      p.time[k] = 0.0f;
      p.mask[k] = std::numeric_limits<unsigned>::max();
      p.id[k] = static_cast<unsigned>(k);
      p.flags[k] = 0;
    }
    occludedW(valid, scene, &context.base, &p);
    for (std::size_t k = 0; k < count; ++k) out[k0 + k] = p.tfar[k] < 0.0f ? 1 : 0;
  }
}

}  // namespace

OcclusionScene::OcclusionScene(const Patches& patches)
    : frame_(kernelFrame(patches)),
      scene_(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION) {
  // One mesh, three vertices per patch: primitive id = patch id
  const Index n = patches.size();
  Vec3Field vertices(3 * n, 3);
  Eigen::Matrix<int, Eigen::Dynamic, 3> faces(n, 3);
  for (Index i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const Vec3 v(patches.vertices(i, 3 * c), patches.vertices(i, 3 * c + 1),
                   patches.vertices(i, 3 * c + 2));
      vertices.row(3 * i + c) = frame_.fromWorld(v).transpose();
      faces(i, c) = static_cast<int>(3 * i + c);
    }
  }
  scene_.addMesh(vertices, faces);
  scene_.commit();
}

SegmentQuery OcclusionScene::query(Index from, const Vec3& a, Index to, const Vec3& b) const {
  const Vec3 fa = frame_.fromWorld(a), fb = frame_.fromWorld(b);
  SegmentQuery q;
  for (int d = 0; d < 3; ++d) {
    q.a[d] = static_cast<float>(fa[d]);
    q.b[d] = static_cast<float>(fb[d]);
  }
  q.from = static_cast<unsigned>(from);
  q.to = static_cast<unsigned>(to);
  return q;
}

bool OcclusionScene::occluded(const SegmentQuery& q) const {
  ExclusionContext context;
  initContext(context, &q);
  RTCRay ray;
  setRay(ray, q, 0);
  rtcOccluded1(scene_.handle(), &context.base, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

void OcclusionScene::occluded(std::span<const SegmentQuery> queries, std::span<std::uint8_t> out,
                              RayBatch batch) const {
  if (out.size() != queries.size()) throw std::invalid_argument("OcclusionScene: out size");
  const RTCScene scene = scene_.handle();
  switch (batch) {
    case RayBatch::Single:
      for (std::size_t k = 0; k < queries.size(); ++k) out[k] = occluded(queries[k]) ? 1 : 0;
      return;
    case RayBatch::Packet8:
      tracePackets<8, RTCRay8>(scene, queries, out, rtcOccluded8);
      return;
    case RayBatch::Packet16:
      tracePackets<16, RTCRay16>(scene, queries, out, rtcOccluded16);
      return;
    case RayBatch::Stream: {
      std::vector<RTCRay> rays(queries.size());
      for (std::size_t k = 0; k < queries.size(); ++k) {
        setRay(rays[k], queries[k], static_cast<unsigned>(k));
      }
      ExclusionContext context;
      initContext(context, queries.data());
      rtcOccluded1M(scene, &context.base, rays.data(), static_cast<unsigned>(rays.size()),
                    sizeof(RTCRay));
      for (std::size_t k = 0; k < queries.size(); ++k) out[k] = rays[k].tfar < 0.0f ? 1 : 0;
      return;
    }
  }
}

}  // namespace radfmm
