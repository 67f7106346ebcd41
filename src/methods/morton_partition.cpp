#include "methods/morton_partition.hpp"

#include <algorithm>
#include <span>

namespace radfmm {
namespace {

size_t at(int i) { return static_cast<size_t>(i); }
size_t row(Index i) { return static_cast<size_t>(i); }

Index sumOfPatches(const BoxTree& t, std::span<const int> sources) {
  Index s = 0;
  for (int source : sources) s += t.patchesIn(source);
  return s;
}

// The estimated work of every row, in P2P pair units (dual_tree.hpp's
// prices, the costs the lists were made with): a node's far work spread
// evenly over its rows, a leaf's P2P and M2P work over its own.
std::vector<double> rowWork(const BoxTree& t, const DualTreeLists& lists, int points,
                            const FarCosts& costs) {
  const auto p = static_cast<double>(points);
  const auto n = t.order.size();
  std::vector<double> diff(n + 1, 0.0);
  for (int node = 0; node < t.nodes(); ++node) {
    const Index size = t.patchesIn(node);
    if (size == 0) continue;
    double w = costs.m2l(points) * static_cast<double>(lists.far.of(node).size()) +
               costs.tensor * p * static_cast<double>(sumOfPatches(t, lists.p2l.of(node)));
    if (t.isLeaf(node)) {
      w += static_cast<double>(size) * static_cast<double>(sumOfPatches(t, lists.direct.of(node)));
      w += costs.tensor * p * static_cast<double>(size) * static_cast<double>(lists.m2p.of(node).size());
    }
    diff[row(t.patchBegin[at(node)])] += w / static_cast<double>(size);
    diff[row(t.patchEnd[at(node)])] -= w / static_cast<double>(size);
  }
  std::vector<double> work(n);
  double running = 0.0;
  for (size_t r = 0; r < n; ++r) work[r] = running += diff[r];
  return work;
}

}  // namespace

PartitionEstimate estimatePartition(const BoxTree& t, const DualTreeLists& lists, int ranks,
                                    int points, const FarCosts& costs) {
  PartitionEstimate out{ranks, std::vector<RankShare>(at(std::max(ranks, 0)))};
  const auto n = t.order.size();
  if (ranks < 1 || n == 0) return out;

  // Leaves cut by the midpoint of their work on the cumulative curve
  const std::vector<double> work = rowWork(t, lists, points, costs);
  double total = 0.0;
  for (double w : work) total += w;
  std::vector<int> rowOwner(n, 0);
  double before = 0.0;
  for (int leaf : t.leaves) {
    double w = 0.0;
    for (Index r = t.patchBegin[at(leaf)]; r < t.patchEnd[at(leaf)]; ++r) w += work[row(r)];
    const int owner = total > 0.0 ? std::min(ranks - 1, static_cast<int>((before + 0.5 * w) / total * ranks)) : 0;
    for (Index r = t.patchBegin[at(leaf)]; r < t.patchEnd[at(leaf)]; ++r) rowOwner[row(r)] = owner;
    before += w;
  }
  // Rank r's rows: [first[r], last[r]) (owners ascend along the rows)
  std::vector<Index> first(at(ranks), 0), last(at(ranks), 0);
  for (size_t r = n; r-- > 0;) first[at(rowOwner[r])] = static_cast<Index>(r);
  for (size_t r = 0; r < n; ++r) last[at(rowOwner[r])] = static_cast<Index>(r) + 1;
  for (int q = 0; q < ranks; ++q) out.perRank[at(q)].rows = last[at(q)] > first[at(q)] ? last[at(q)] - first[at(q)] : 0;

  // Each node's ranks: [lo, hi]
  const int nodes = t.nodes();
  std::vector<int> lo(at(nodes), -1), hi(at(nodes), -1);
  for (int node = 0; node < nodes; ++node) {
    if (t.patchesIn(node) == 0) continue;
    lo[at(node)] = rowOwner[row(t.patchBegin[at(node)])];
    hi[at(node)] = rowOwner[row(t.patchEnd[at(node)] - 1)];
  }

  // The one process's work per stage, for the shares
  double p2pAll = 0, m2pAll = 0, p2lAll = 0;
  for (int node = 0; node < nodes; ++node) {
    const auto size = static_cast<double>(t.patchesIn(node));
    p2lAll += static_cast<double>(sumOfPatches(t, lists.p2l.of(node)));
    if (!t.isLeaf(node)) continue;
    p2pAll += size * static_cast<double>(sumOfPatches(t, lists.direct.of(node)));
    m2pAll += size * static_cast<double>(lists.m2p.of(node).size());
  }
  const auto m2lAll = static_cast<double>(lists.far.entries());
  const auto share = [](double part, double all) { return all > 0.0 ? part / all : 0.0; };

  std::vector<int> seenNode(at(nodes), -1), seenRow(n, -1);
  std::vector<char> peer(at(ranks));
  for (int q = 0; q < ranks; ++q) {
    RankShare& s = out.perRank[at(q)];
    std::fill(peer.begin(), peer.end(), 0);
    double p2p = 0, m2l = 0, m2p = 0, p2l = 0, own = 0;
    // The multipole of `source` on rank q: its own only if no other rank holds part of it
    const auto multipole = [&](int source) {
      const auto u = at(source);
      if (lo[u] == q && hi[u] == q) return;
      for (int o = lo[u]; o <= hi[u]; ++o) {
        if (o != q && out.perRank[at(o)].rows > 0) peer[at(o)] = 1;
      }
      if (seenNode[u] != q) {
        seenNode[u] = q;
        ++s.remoteMultipoles;
      }
    };
    // The patches of `source` that other ranks hold: outside [first, last)
    const auto patches = [&](int source) {
      const Index b = t.patchBegin[at(source)], e = t.patchEnd[at(source)];
      const Index cuts[2][2] = {{b, std::min(e, first[at(q)])}, {std::max(b, last[at(q)]), e}};
      for (const auto& c : cuts) {
        for (Index r = c[0]; r < c[1]; ++r) {
          peer[at(rowOwner[row(r)])] = 1;
          if (seenRow[row(r)] != q) {
            seenRow[row(r)] = q;
            ++s.remotePatches;
          }
        }
      }
    };
    for (int node = 0; node < nodes; ++node) {
      const auto u = at(node);
      if (lo[u] < 0 || q < lo[u] || q > hi[u]) continue;
      own += 1;
      if (hi[u] > lo[u]) ++s.sharedNodes;
      m2l += static_cast<double>(lists.far.of(node).size());
      for (int source : lists.far.of(node)) multipole(source);
      p2l += static_cast<double>(sumOfPatches(t, lists.p2l.of(node)));
      for (int source : lists.p2l.of(node)) patches(source);
      if (!t.isLeaf(node)) continue;
      const auto size = static_cast<double>(t.patchesIn(node));
      p2p += size * static_cast<double>(sumOfPatches(t, lists.direct.of(node)));
      for (int source : lists.direct.of(node)) patches(source);
      m2p += size * static_cast<double>(lists.m2p.of(node).size());
      for (int source : lists.m2p.of(node)) multipole(source);
    }
    s.p2p = share(p2p, p2pAll);
    s.m2l = share(m2l, m2lAll);
    s.m2p = share(m2p, m2pAll);
    s.p2l = share(p2l, p2lAll);
    s.m2m = share(own, static_cast<double>(nodes));
    s.peers = static_cast<int>(std::count(peer.begin(), peer.end(), 1));
  }
  return out;
}

nlohmann::json partitionJson(const BoxTree& tree, const DualTreeLists& lists, int points, const FarCosts& costs,
                             std::size_t bytesPerValue) {
  nlohmann::json ranks = nlohmann::json::array();
  for (int p = 2; p <= 64; p *= 2) {
    const PartitionEstimate e = estimatePartition(tree, lists, p, points, costs);
    nlohmann::json perRank = nlohmann::json::array();
    for (const RankShare& r : e.perRank) {
      perRank.push_back({{"rows", r.rows}, {"p2p", r.p2p}, {"m2l", r.m2l}, {"m2p", r.m2p},
                         {"p2l", r.p2l}, {"nodes", r.m2m},
                         {"remote_multipoles", r.remoteMultipoles},
                         {"remote_patches", r.remotePatches}, {"shared_nodes", r.sharedNodes},
                         {"peers", r.peers}});
    }
    ranks.push_back({{"ranks", p}, {"per_rank", perRank}});
  }
  return {{"values_per_multipole", 9 * points}, {"bytes_per_value", bytesPerValue}, {"by_ranks", ranks}};
}

}  // namespace radfmm
