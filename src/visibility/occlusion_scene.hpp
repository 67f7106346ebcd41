#pragma once
// Occlusion queries between points on the patches (method.md, section 5):
// is the segment from a point of patch i to a point of patch j cut by any
// other patch? Any hit ends a query (Embree's rtcOccluded), so a query costs
// less than the renderer's nearest-hit ray.
//
// Robust against self-hits and scale-free by construction:
//  - the scene is the patches' triangles in the kernel frame
//    (scene/patches.hpp), so a scene in millimetres and the same scene in
//    metres give the same floats, hence the same answers;
//  - the two end triangles never count (a filter on Embree's primitive id:
//    primitive id = patch id), so no epsilon has to lift the ends off their
//    own surfaces;
//  - the segment is traced for t in [kSegmentEnds, 1 - kSegmentEnds] of its
//    own length, a relative margin that only guards the ends' neighbours
//    against float rounding where a segment grazes them.

#include <cstdint>
#include <span>

#include "scene/patches.hpp"
#include "visibility/embree_scene.hpp"

namespace radfmm {

// The part of a segment at either end not traced, relative to its length.
// Sample points lie inside their triangles (at least a twelfth of a height
// from an edge at 16 samples), so a neighbour of an end triangle meets the
// segment only where the segment leaves that triangle at a grazing angle;
// 1e-4 is far above float rounding (6e-8) in the kernel frame and far below
// any gap between an end and a true occluder in the scenes here.
inline constexpr float kSegmentEnds = 1e-4f;

// One query: from point a on patch `from` to point b on patch `to`, both in
// the kernel frame (KernelFrame::fromWorld).
struct SegmentQuery {
  float a[3];
  float b[3];
  unsigned from = 0, to = 0;
};

// How a batch is handed to Embree (bench/bench_occlusion.cpp measures them).
// Two runs on this shared 2-core machine, one core, scene C: random
// centroid pairs at N = 5,048 and 100,294, a stream traced 1.4-3.1x the rays
// per second of single rays (14.5 M/s at best), packets of 16 1.3-2.1x, of
// 8 1.0-1.5x; the setup's rows (one receiver against the rest, coherent),
// a stream 1.4-1.8x single rays (17.6 M/s at best). Streams are the default.
enum class RayBatch { Single, Packet8, Packet16, Stream };

class OcclusionScene {
 public:
  explicit OcclusionScene(const Patches& patches);

  const KernelFrame& frame() const { return frame_; }

  // Whether the open segment of q is cut by a patch other than its ends.
  // Thread-safe.
  bool occluded(const SegmentQuery& q) const;

  // out[k] = 1 if queries[k] is occluded, else 0. Thread-safe; each call
  // traces its batch on the calling thread.
  void occluded(std::span<const SegmentQuery> queries, std::span<std::uint8_t> out,
                RayBatch batch = RayBatch::Stream) const;

  // The query from world points a (on patch from) and b (on patch to).
  SegmentQuery query(Index from, const Vec3& a, Index to, const Vec3& b) const;

 private:
  KernelFrame frame_;
  EmbreeScene scene_;
};

}  // namespace radfmm
