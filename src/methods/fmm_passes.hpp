#pragma once
// The passes the box methods are made of, named as in exafmm-t and Ying,
// Biros and Zorin (2004). Each far or near pass is one primitive: the
// targets of a node gather, by the pair kernel, the source rows that the
// node's interaction list reaches in some stacked point cloud:
//
//   P2P  patches   <- patches of U     (near field, Eq. 2 pair by pair)
//   M2P  patches   <- S-proxies of V   (pre-FMM S)
//   P2L  R-checks  <- patches of V     (pre-FMM R)
//   M2L  R-checks  <- S-proxies of V   (SLFMM)
//   L2P  patches   <- own R-proxies
//
// P2M (sources to S-proxy values) and the R-fit (check values to R-proxy
// values) are the per-node matrix products of Eq. (9), in the methods.
// Lists hold node ids; they are compiled once in setup into merged index
// ranges of the cloud they read, and a list of several ranges is packed
// into one run at each gather (gatherRanges), so the pair loop sweeps long
// contiguous runs whatever the list's shape.

#include <omp.h>

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "boxes/interaction_lists.hpp"
#include "kernel/p2p.hpp"
#include "kernel/p2p_in_plane.hpp"

namespace radfmm {

// Half-open index ranges [first, second).
using Ranges = std::vector<std::pair<Index, Index>>;

// The rows of a stacked array that each node owns: [begin[n], end[n]),
// empty for nodes that own none (#nodes each).
struct NodeRows {
  std::vector<Index> begin, end;
};

// The rows of `rows` over `nodes`, in list order, adjacent runs merged.
inline Ranges rangesOfNodes(std::span<const int> nodes, const NodeRows& rows) {
  Ranges out;
  for (int n : nodes) {
    const Index first = rows.begin[static_cast<size_t>(n)];
    const Index last = rows.end[static_cast<size_t>(n)];
    if (first == last) continue;
    if (!out.empty() && out.back().second == first) {
      out.back().second = last;
    } else {
      out.emplace_back(first, last);
    }
  }
  return out;
}

// One Ranges per node: the source rows its list reaches.
inline std::vector<Ranges> compileList(const InteractionList& list, const NodeRows& sourceRows) {
  const auto nodes = static_cast<int>(list.begin.size()) - 1;
  std::vector<Ranges> compiled(static_cast<size_t>(nodes));
  for (int t = 0; t < nodes; ++t) compiled[static_cast<size_t>(t)] = rangesOfNodes(list.of(t), sourceRows);
  return compiled;
}

// Rows of one tile of gatherList (kTargetTile) are also what gatherRun
// sweeps each source block with: a block is brought into cache once per
// tile and then read by every group of four rows.
constexpr Index kGatherTile = 256;
static_assert(kGatherTile % kGatherRows == 0, "tiles of whole groups of four rows");

// out.row(r) += the gather at target r in [r0, r1) of sources [first,
// last). Partial sums run in Real over blocks of at most kSourceBlock
// sources and are added in double, as in the direct method: float's
// accumulation error is bounded by the block length, not by the far field's.
// Sources outer, rows inner: each block is swept by every group of four
// rows of the tile (up to kGatherTile rows) while it is in cache (L1 or L2:
// a point cloud's nine arrays of a block are 36 KB in float, 64 KB with
// moments).
// Sources in one coordinate plane (`plane`, with moments) take the
// in-plane kernel for the groups of four rows (kernel/p2p_in_plane.hpp).
template <typename Real, typename Out>
void gatherRun(const PointCloud<Real>& targets, Index r0, Index r1, const PointCloud<Real>& sources,
               const SourceWeights<Real>& w, Index first, Index last, Out&& out,
               SourcePlane plane = {}) {
  for (Index t0 = r0; t0 < r1; t0 += kGatherTile) {
    const Index t1 = std::min(r1, t0 + kGatherTile);
    double acc[kGatherTile][3];
    std::fill_n(&acc[0][0], 3 * (t1 - t0), 0.0);  // the tile's rows only: small targets call this per range
    for (Index j0 = first; j0 < last; j0 += kSourceBlock) {
      const Index j1 = std::min(last, j0 + kSourceBlock);
      // Four rows at a time (p2pGather4: each source loaded once for the
      // four), then the rest one by one
      Index r = t0;
      for (; r + kGatherRows <= t1; r += kGatherRows) {
        const Index rows[kGatherRows] = {r, r + 1, r + 2, r + 3};
        Real part[kGatherRows][3];
        p2pGather4Of(plane, targets, rows, sources, w, j0, j1, part);
        for (int k = 0; k < kGatherRows; ++k) {
          double* a = acc[r - t0 + k];
          a[0] += part[k][0];
          a[1] += part[k][1];
          a[2] += part[k][2];
        }
      }
      for (; r < t1; ++r) {
        const auto i = static_cast<size_t>(r);
        Real part[3];
        p2pGather(targets.x[i], targets.y[i], targets.z[i], targets.nx[i], targets.ny[i], targets.nz[i], sources,
                  w, j0, j1, part);
        double* a = acc[r - t0];
        a[0] += part[0];
        a[1] += part[1];
        a[2] += part[2];
      }
    }
    for (Index r = t0; r < t1; ++r) {
      out(r, 0) += acc[r - t0][0];
      out(r, 1) += acc[r - t0][1];
      out(r, 2) += acc[r - t0][2];
    }
  }
}

// The sources of a list's ranges copied end to end, with their weights and
// moments: the arrays the pair loops read (areaOverPi is folded into w and
// not copied). gatherRanges keeps one per thread and Real
// (threadPackedSources), reused for the thread's life across operators: it
// grows to the longest list the thread packs (scene A at N = 1e6: lists of
// about 40,000 sources on average, 2.6 MB with moments; the box methods'
// V lists at small K nearly N), not counted in the methods' setup bytes.
template <typename Real>
struct PackedSources {
  PointCloud<Real> cloud;
  SourceWeights<Real> w;
};

template <typename Real>
PackedSources<Real>& threadPackedSources() {
  thread_local PackedSources<Real> packed;
  return packed;
}

template <typename Real>
void packRanges(const PointCloud<Real>& s, const SourceWeights<Real>& w, const Ranges& ranges,
                PackedSources<Real>& p) {
  size_t n = 0;
  for (const auto& [first, last] : ranges) n += static_cast<size_t>(last - first);
  const auto copy = [&](const std::vector<Real>& from, std::vector<Real>& to) {
    to.resize(n);
    size_t k = 0;
    for (const auto& [first, last] : ranges) {
      std::copy(from.begin() + first, from.begin() + last, to.begin() + static_cast<std::ptrdiff_t>(k));
      k += static_cast<size_t>(last - first);
    }
  };
  PointCloud<Real>& c = p.cloud;
  copy(s.x, c.x), copy(s.y, c.y), copy(s.z, c.z);
  copy(s.nx, c.nx), copy(s.ny, c.ny), copy(s.nz, c.nz);
  copy(w.r, p.w.r), copy(w.g, p.w.g), copy(w.b, p.w.b);
  // Without moments the packed cloud has none either (hasMoments() false)
  const bool moments = s.hasMoments();
  const auto copyOrClear = [&](const std::vector<Real>& from, std::vector<Real>& to) {
    moments ? copy(from, to) : to.clear();
  };
  for (size_t m = 0; m < s.moment.size(); ++m) copyOrClear(s.moment[m], c.moment[m]);
  copyOrClear(s.momentInvSize2, c.momentInvSize2);
}

// Targets below this many rows (two groups of four) gather range by range:
// the copy of a list costs about one pass over it, which a few rows' pairs
// would not repay (a guess, not measured: such targets are tiles' tails and
// tiny leaves, a small share of the pairs).
constexpr Index kPackRows = 2 * kGatherRows;

// out.row(r) += the gather at target r in [r0, r1) of the sources in
// `ranges` (gatherRun's sums). A list of several ranges is first packed
// into one run (PackedSources): every gather with several ranges, mlfmm's
// P2P and the box methods' P2P over U lists and M2P, P2L and M2L over V
// lists alike. mlfmm's lists reach hundreds of leaves (scene A at N = 1e6:
// about 400 source leaves of about 100 patches a target leaf), and on
// those short ranges the pair loop's per-call work (its reductions and
// tails) and the reads of the whole list once per four rows ran its P2P
// at about half the direct method's pair rate. Packed, A's P2P at 1e6 took 4.8 s against
// 8.3 s (quiet machine, one run each; README, "P2P over packed lists").
// The partial sums are then over blocks of the packed run: sums move at
// float's rounding. With this compiler and flags they do not depend on
// where the packed arrays lie in memory (the loops do not peel for
// alignment; checked by tests/test_gather_ranges.cpp for p2pGather4 and
// p2pGather, with and without moments), so each row's sum is the same
// whichever thread packs it.
template <typename Real, typename Out>
void gatherRanges(const PointCloud<Real>& targets, Index r0, Index r1,
                  const PointCloud<Real>& sources, const SourceWeights<Real>& w,
                  const Ranges& ranges, Out&& out, SourcePlane plane = {}) {
  if (ranges.empty()) return;
  if (ranges.size() == 1 || r1 - r0 < kPackRows) {
    for (const auto& [first, last] : ranges) {
      gatherRun(targets, r0, r1, sources, w, first, last, out, plane);
    }
    return;
  }
  PackedSources<Real>& packed = threadPackedSources<Real>();
  packRanges(sources, w, ranges, packed);
  gatherRun(targets, r0, r1, packed.cloud, packed.w, 0, packed.cloud.size(), out, plane);
}

// Rows per parallel task of gatherList: a node's rows are split into tiles
// so that few or uneven nodes (K = 1 is one node holding every patch) still
// spread over the threads. A row's sum depends on the tiling only through
// its tile's row count (under kPackRows range by range, else packed; in a
// group of four or not), never on the threads. A tile packs its list once
// (gatherRanges): 256 rows, a whole leaf of mlfmm's default size (64
// before packing; an intermediate build, sources outer and rows inner
// but unpacked, took 7.1 s for scene A's P2P at N = 1e6 with 64-row tiles
// and 6.7 s with 256, one run each on an idle machine, against 8.3 s quiet
// for 3d0c178).
constexpr Index kTargetTile = kGatherTile;

// For every node in `targetNodes` (in parallel, by tiles of its rows): its
// rows of `targets` gather `compiled[node]` of `sources`, added into out
// (#target rows by 3).
template <typename Real>
void gatherList(const PointCloud<Real>& targets, const NodeRows& targetRows,
                std::span<const int> targetNodes, const PointCloud<Real>& sources,
                const SourceWeights<Real>& w, const std::vector<Ranges>& compiled, RgbField& out,
                SourcePlane plane = {}) {
  struct Tile {
    size_t node;
    Index r0, r1;
  };
  std::vector<Tile> tiles;
  for (int node : targetNodes) {
    const auto t = static_cast<size_t>(node);
    for (Index r0 = targetRows.begin[t]; r0 < targetRows.end[t]; r0 += kTargetTile) {
      tiles.push_back({t, r0, std::min(targetRows.end[t], r0 + kTargetTile)});
    }
  }
  const auto count = static_cast<Index>(tiles.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (Index k = 0; k < count; ++k) {
    const Tile& tile = tiles[static_cast<size_t>(k)];
    gatherRanges(targets, tile.r0, tile.r1, sources, w, compiled[tile.node], out, plane);
  }
}

}  // namespace radfmm
