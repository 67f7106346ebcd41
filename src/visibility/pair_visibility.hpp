#pragma once
// Pair visibility V_ij in [0, 1] (method.md, section 5): the fraction of k
// segments between sample points of triangles i and j that no other patch
// cuts. Samples are stratified: triangle i is cut into m^2 congruent
// triangles (k = m^2) and each contributes its centroid (k = 1: the
// centroid itself, one ray per pair). Segment a joins sample a of the
// lower-numbered patch to sample pi(a) of the other, pi a fixed stride
// permutation that spreads the pairs over both triangles; the segments
// depend only on the unordered pair, so V_ij = V_ji exactly and reciprocity
// A_i F_ij V_ij = A_j F_ji V_ji holds whenever it held without V.

#include <array>
#include <cstdint>
#include <vector>

#include "visibility/occlusion_scene.hpp"

namespace radfmm {

// The default k, chosen by measurement (see the .cpp).
extern const int kDefaultVisibilitySamples;
// At most this many samples per pair: the setup's rays (k per candidate
// pair, O(N^2) for direct) are then the cost of the whole solve, for a
// reference; and a pair's unoccluded count below k must fit in one byte.
extern const int kMaxVisibilitySamples;

// Throws InputError naming --visibility-samples unless k is a square in
// [1, kMaxVisibilitySamples].
void checkVisibilitySamples(long k);

// The k stratified sample points of every patch in the kernel frame of
// `scene`, and V for a pair of patches from them.
class PairVisibility {
 public:
  PairVisibility(const Patches& patches, const OcclusionScene& scene, int samples);

  int samples() const { return k_; }
  // Appends the k queries of pair {i, j} (i != j) to `out`.
  void appendQueries(Index i, Index j, std::vector<SegmentQuery>& out) const;
  // Appends segment a (0 <= a < k) of those, alone.
  void appendQuery(Index i, Index j, int a, std::vector<SegmentQuery>& out) const;
  // V_ij: the unoccluded fraction of the pair's k segments (k rays).
  double operator()(Index i, Index j) const;
  // V from the occlusion flags of one pair's k queries.
  double fraction(const std::uint8_t* occluded) const;

 private:
  const OcclusionScene& scene_;
  int k_;
  int stride_;
  std::vector<float> points_;  // #N * k * 3, patch-major
};

// The barycentric weights (on v1 and v2; v0 takes the rest) of the k = m^2
// stratified samples, in a fixed order.
std::vector<std::array<double, 2>> stratifiedSamples(int k);

}  // namespace radfmm
