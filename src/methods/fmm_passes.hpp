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
// ranges of the cloud they read, so the pair loop sweeps long contiguous
// runs whatever the list's shape.

#include <omp.h>

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "boxes/interaction_lists.hpp"
#include "kernel/p2p.hpp"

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

// out.row(r) += the gather at target r in [r0, r1) of the sources in
// `ranges`. Partial sums run in Real over blocks of at most kSourceBlock
// sources and are added in double, as in the direct method: float's
// accumulation error is bounded by the block length, not by the far field's.
template <typename Real, typename Out>
void gatherRanges(const PointCloud<Real>& targets, Index r0, Index r1,
                  const PointCloud<Real>& sources, const SourceWeights<Real>& w,
                  const Ranges& ranges, Out&& out) {
  // Four rows at a time (p2pGather4: each source loaded once for the four;
  // the lists' ranges are short, so the per-call work of one row's gather
  // is shared too), then the rest one by one
  Index r = r0;
  for (; r + kGatherRows <= r1; r += kGatherRows) {
    const Index rows[kGatherRows] = {r, r + 1, r + 2, r + 3};
    double acc[kGatherRows][3] = {};
    for (const auto& [first, last] : ranges) {
      for (Index j0 = first; j0 < last; j0 += kSourceBlock) {
        Real part[kGatherRows][3];
        p2pGather4(targets, rows, sources, w, j0, std::min(last, j0 + kSourceBlock), part);
        for (int k = 0; k < kGatherRows; ++k) {
          acc[k][0] += part[k][0];
          acc[k][1] += part[k][1];
          acc[k][2] += part[k][2];
        }
      }
    }
    for (int k = 0; k < kGatherRows; ++k) {
      out(r + k, 0) += acc[k][0];
      out(r + k, 1) += acc[k][1];
      out(r + k, 2) += acc[k][2];
    }
  }
  for (; r < r1; ++r) {
    const auto i = static_cast<size_t>(r);
    double acc[3] = {0, 0, 0};
    for (const auto& [first, last] : ranges) {
      for (Index j0 = first; j0 < last; j0 += kSourceBlock) {
        Real part[3];
        p2pGather(targets.x[i], targets.y[i], targets.z[i], targets.nx[i], targets.ny[i],
                  targets.nz[i], sources, w, j0, std::min(last, j0 + kSourceBlock), part);
        acc[0] += part[0];
        acc[1] += part[1];
        acc[2] += part[2];
      }
    }
    out(r, 0) += acc[0];
    out(r, 1) += acc[1];
    out(r, 2) += acc[2];
  }
}

// Rows per parallel task of gatherList: a node's rows are split into tiles
// so that few or uneven nodes (K = 1 is one node holding every patch) still
// spread over the threads. A row's sum does not depend on the tiling.
constexpr Index kTargetTile = 64;

// For every node in `targetNodes` (in parallel, by tiles of its rows): its
// rows of `targets` gather `compiled[node]` of `sources`, added into out
// (#target rows by 3).
template <typename Real>
void gatherList(const PointCloud<Real>& targets, const NodeRows& targetRows,
                std::span<const int> targetNodes, const PointCloud<Real>& sources,
                const SourceWeights<Real>& w, const std::vector<Ranges>& compiled,
                RgbField& out) {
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
    gatherRanges(targets, tile.r0, tile.r1, sources, w, compiled[tile.node], out);
  }
}

}  // namespace radfmm
