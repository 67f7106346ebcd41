#include "methods/mirrored_p2p.hpp"

#include <algorithm>

namespace radfmm {

namespace {

auto at(Index i) { return static_cast<std::size_t>(i); }

// Rows of T taken together by ownerBlock's loop: each source's data and
// each column's sums are loaded and stored once for kTileRows rows, not
// for every row (a column update costs about as much as the kernel it
// saves, so without the tile the mirrored pass gained nothing).
constexpr Index kTileRows = 4;

// One owner T against all its partners: rowSums (|T| x 3) = the rows'
// gathers of the partners, col (three arrays, one value per column) = the
// partners' rows' gathers of T. Rows in blocks of kSourceBlock sources and
// columns over at most kSourceBlock rows of T (a leaf that fits) run in
// Real, as the gather's partial sums do; their totals are added in double.
template <typename Real>
void ownerBlock(const PointCloud<Real>& c, const SourceWeights<Real>& w, Index t0, Index t1,
                const MirroredPairs::Run* runs, Index runCount, Index firstColumn, double* rowSums,
                Real* __restrict colR, Real* __restrict colG, Real* __restrict colB) {
  for (Index i0 = t0; i0 < t1; i0 += kTileRows) {
    // A tile of kTileRows rows; past T's end, rows of zero weight at T's
    // last row (their terms add 0 to the columns, their rows are dropped)
    Real px[kTileRows], py[kTileRows], pz[kTileRows], qx[kTileRows], qy[kTileRows], qz[kTileRows];
    Real vr[kTileRows], vg[kTileRows], vb[kTileRows];
    for (Index k = 0; k < kTileRows; ++k) {
      const Index i = std::min(i0 + k, t1 - 1);
      const auto u = at(i);
      const bool real = i0 + k < t1;
      px[k] = c.x[u], py[k] = c.y[u], pz[k] = c.z[u];
      qx[k] = c.nx[u], qy[k] = c.ny[u], qz[k] = c.nz[u];
      vr[k] = real ? w.r[u] : Real(0), vg[k] = real ? w.g[u] : Real(0), vb[k] = real ? w.b[u] : Real(0);
    }
    double row[kTileRows][3] = {};
    for (Index k = 0; k < runCount; ++k) {
      const MirroredPairs::Run& run = runs[k];
      for (Index j0 = run.first; j0 < run.last; j0 += kSourceBlock) {
        const Index j1 = std::min(run.last, j0 + kSourceBlock);
        const Index m = j1 - j0;
        const Real* __restrict sx = c.x.data() + j0;
        const Real* __restrict sy = c.y.data() + j0;
        const Real* __restrict sz = c.z.data() + j0;
        const Real* __restrict snx = c.nx.data() + j0;
        const Real* __restrict sny = c.ny.data() + j0;
        const Real* __restrict snz = c.nz.data() + j0;
        const Real* __restrict wr = w.r.data() + j0;
        const Real* __restrict wg = w.g.data() + j0;
        const Real* __restrict wb = w.b.data() + j0;
        const Index col = run.column - firstColumn + (j0 - run.first);
        Real* __restrict cr = colR + col;
        Real* __restrict cg = colG + col;
        Real* __restrict cb = colB + col;
        Real r0 = 0, g0 = 0, b0 = 0, r1 = 0, g1 = 0, b1 = 0, r2 = 0, g2 = 0, b2 = 0, r3 = 0, g3 = 0, b3 = 0;
#pragma omp simd reduction(+ : r0, g0, b0, r1, g1, b1, r2, g2, b2, r3, g3, b3)
        for (Index j = 0; j < m; ++j) {
          const Real k0 = pointKernel(sx[j] - px[0], sy[j] - py[0], sz[j] - pz[0], qx[0], qy[0], qz[0], snx[j], sny[j], snz[j]);
          const Real k1 = pointKernel(sx[j] - px[1], sy[j] - py[1], sz[j] - pz[1], qx[1], qy[1], qz[1], snx[j], sny[j], snz[j]);
          const Real k2 = pointKernel(sx[j] - px[2], sy[j] - py[2], sz[j] - pz[2], qx[2], qy[2], qz[2], snx[j], sny[j], snz[j]);
          const Real k3 = pointKernel(sx[j] - px[3], sy[j] - py[3], sz[j] - pz[3], qx[3], qy[3], qz[3], snx[j], sny[j], snz[j]);
          r0 += k0 * wr[j], g0 += k0 * wg[j], b0 += k0 * wb[j];
          r1 += k1 * wr[j], g1 += k1 * wg[j], b1 += k1 * wb[j];
          r2 += k2 * wr[j], g2 += k2 * wg[j], b2 += k2 * wb[j];
          r3 += k3 * wr[j], g3 += k3 * wg[j], b3 += k3 * wb[j];
          cr[j] += ((k0 * vr[0] + k1 * vr[1]) + (k2 * vr[2] + k3 * vr[3]));
          cg[j] += ((k0 * vg[0] + k1 * vg[1]) + (k2 * vg[2] + k3 * vg[3]));
          cb[j] += ((k0 * vb[0] + k1 * vb[1]) + (k2 * vb[2] + k3 * vb[3]));
        }
        row[0][0] += r0, row[0][1] += g0, row[0][2] += b0;
        row[1][0] += r1, row[1][1] += g1, row[1][2] += b1;
        row[2][0] += r2, row[2][1] += g2, row[2][2] += b2;
        row[3][0] += r3, row[3][1] += g3, row[3][2] += b3;
      }
    }
    for (Index k = 0; k < kTileRows && i0 + k < t1; ++k) {
      double* out = rowSums + 3 * (i0 + k - t0);
      out[0] = row[k][0];
      out[1] = row[k][1];
      out[2] = row[k][2];
    }
  }
}

}  // namespace

std::size_t MirroredPairs::bytes() const {
  return pairs.size() * sizeof(Pair) + runs.size() * sizeof(Run) + owners.size() * sizeof(Owner) +
         (chunkPairs.size() + chunkOwners.size() + chunkPartners.size() + partnerOrder.size()) * sizeof(Index) +
         partnerPairs.size() * sizeof(std::pair<Index, Index>) + at(bufferRows) * 3 * sizeof(double);
}

MirroredPairs mirroredPairs(const InteractionList& direct, const BoxTree& tree, InteractionList& remaining,
                            double minShare, Index chunkRowLimit) {
  const auto nodes = static_cast<Index>(direct.begin.size()) - 1;
  const auto fits = [&](int n) { return tree.isLeaf(n) && tree.patchesIn(n) <= kSourceBlock; };

  // Whether target's list holds source: lists are sorted by the sources'
  // first rows (directList), which a node shares only with its first
  // descendants, so the search scans the few entries of equal rows
  const auto has = [&](int target, int source) {
    const auto first = direct.source.begin() + direct.begin[at(target)];
    const auto last = direct.source.begin() + direct.begin[at(target) + 1];
    const Index row = tree.patchBegin[at(source)];
    auto it = std::lower_bound(first, last, row, [&](int n, Index r) { return tree.patchBegin[at(n)] < r; });
    for (; it != last && tree.patchBegin[at(*it)] == row; ++it) {
      if (*it == source) return true;
    }
    return false;
  };

  // Which entries are mirrored (both directions, distinct leaves that fit)
  std::vector<char> mirrored(direct.source.size(), 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (Index t = 0; t < nodes; ++t) {
    const int target = static_cast<int>(t);
    if (!fits(target)) continue;
    for (Index e = direct.begin[at(t)]; e < direct.begin[at(t + 1)]; ++e) {
      const int source = direct.source[at(e)];
      mirrored[at(e)] = source != target && fits(source) && has(source, target) ? 1 : 0;
    }
  }

  // Worth it only where most pairs are mirrored
  Index all = 0, mirroredPatchPairs = 0;
  for (Index t = 0; t < nodes; ++t) {
    for (Index e = direct.begin[at(t)]; e < direct.begin[at(t + 1)]; ++e) {
      const Index pairs = tree.patchesIn(static_cast<int>(t)) * tree.patchesIn(direct.source[at(e)]);
      all += pairs;
      if (mirrored[at(e)]) mirroredPatchPairs += pairs;
    }
  }
  if (mirroredPatchPairs == 0 || static_cast<double>(mirroredPatchPairs) < minShare * static_cast<double>(all)) {
    remaining = direct;
    return MirroredPairs{};
  }

  // The gather keeps the rest, in its order
  remaining.begin.assign(at(nodes) + 1, 0);
  remaining.source.clear();
  for (Index t = 0; t < nodes; ++t) {
    for (Index e = direct.begin[at(t)]; e < direct.begin[at(t + 1)]; ++e) {
      if (!mirrored[at(e)]) remaining.source.push_back(direct.source[at(e)]);
    }
    remaining.begin[at(t) + 1] = static_cast<Index>(remaining.source.size());
  }

  // Pairs by owner in leaf (row) order, chunked at owners' ends
  MirroredPairs out;
  Index chunkRows = 0;
  const auto closeChunk = [&] {
    const Index c0 = out.chunkPairs.back();
    const auto c1 = static_cast<Index>(out.pairs.size());
    if (c1 == c0) return;
    // The partners' column sums, grouped by partner, each in pair order
    std::vector<std::pair<Index, Index>> byPartner;  // (partner's first row, pair)
    for (Index p = c0; p < c1; ++p) byPartner.emplace_back(tree.patchBegin[at(out.pairs[at(p)].partner)], p);
    std::sort(byPartner.begin(), byPartner.end());
    for (std::size_t k = 0; k < byPartner.size(); ++k) {
      if (k == 0 || byPartner[k].first != byPartner[k - 1].first) {
        out.partnerPairs.emplace_back(static_cast<Index>(out.partnerOrder.size()), 0);
      }
      out.partnerOrder.push_back(byPartner[k].second);
      out.partnerPairs.back().second = static_cast<Index>(out.partnerOrder.size());
    }
    out.chunkPairs.push_back(c1);
    out.chunkOwners.push_back(static_cast<Index>(out.owners.size()));
    out.chunkPartners.push_back(static_cast<Index>(out.partnerPairs.size()));
    out.bufferRows = std::max(out.bufferRows, chunkRows);
    chunkRows = 0;
  };
  for (int owner : tree.leaves) {
    const auto p0 = static_cast<Index>(out.pairs.size());
    Index rows = 0;
    for (Index e = direct.begin[at(owner)]; e < direct.begin[at(owner) + 1]; ++e) {
      const int partner = direct.source[at(e)];
      if (!mirrored[at(e)] || tree.patchBegin[at(partner)] < tree.patchBegin[at(owner)]) continue;
      out.pairs.push_back({owner, partner, 0});
      rows += tree.patchesIn(partner);
      out.patchPairs += 2 * tree.patchesIn(owner) * tree.patchesIn(partner);
    }
    if (rows == 0) continue;
    if (chunkRows > 0 && chunkRows + rows > chunkRowLimit) {
      // This owner starts the next chunk: move its pairs there
      std::vector<MirroredPairs::Pair> mine(out.pairs.begin() + p0, out.pairs.end());
      out.pairs.resize(at(p0));
      closeChunk();
      out.pairs.insert(out.pairs.end(), mine.begin(), mine.end());
    }
    // Columns in pair order; partners adjacent in rows merged into runs
    MirroredPairs::Owner o{owner, static_cast<Index>(out.runs.size()), 0, chunkRows, rows};
    for (Index p = p0; p < static_cast<Index>(out.pairs.size()); ++p) {
      MirroredPairs::Pair& pair = out.pairs[at(p)];
      pair.column = chunkRows;
      const Index first = tree.patchBegin[at(pair.partner)], last = tree.patchEnd[at(pair.partner)];
      if (out.runs.size() > at(o.runBegin) && out.runs.back().last == first) {
        out.runs.back().last = last;
      } else {
        out.runs.push_back({first, last, chunkRows});
      }
      chunkRows += last - first;
    }
    o.runEnd = static_cast<Index>(out.runs.size());
    out.owners.push_back(o);
  }
  closeChunk();
  return out;
}

template <typename Real>
void applyMirrored(const MirroredPairs& mirrored, const BoxTree& tree, const PointCloud<Real>& cloud,
                   const SourceWeights<Real>& w, RgbField& out, std::vector<double>& buffer) {
  buffer.resize(at(mirrored.bufferRows) * 3);
  const auto chunks = static_cast<Index>(mirrored.chunkPairs.size()) - 1;
  for (Index c = 0; c < chunks; ++c) {
    // Each owner against its partners: its rows here, their columns to the buffer
#pragma omp parallel for schedule(dynamic, 1)
    for (Index g = mirrored.chunkOwners[at(c)]; g < mirrored.chunkOwners[at(c + 1)]; ++g) {
      const MirroredPairs::Owner& o = mirrored.owners[at(g)];
      const Index t0 = tree.patchBegin[at(o.leaf)], t1 = tree.patchEnd[at(o.leaf)];
      thread_local std::vector<Real> colR, colG, colB;
      for (auto* v : {&colR, &colG, &colB}) v->assign(at(o.columns), Real(0));
      double rowSums[3 * kSourceBlock];
      ownerBlock(cloud, w, t0, t1, mirrored.runs.data() + o.runBegin, o.runEnd - o.runBegin, o.column, rowSums,
                 colR.data(), colG.data(), colB.data());
      for (Index r = t0; r < t1; ++r) {
        for (int ch = 0; ch < 3; ++ch) out(r, ch) += rowSums[3 * (r - t0) + ch];
      }
      double* columns = buffer.data() + 3 * o.column;
      for (Index k = 0; k < o.columns; ++k) {
        columns[3 * k] = colR[at(k)];
        columns[3 * k + 1] = colG[at(k)];
        columns[3 * k + 2] = colB[at(k)];
      }
    }
    // Each partner's columns, in pair order
#pragma omp parallel for schedule(dynamic, 16)
    for (Index g = mirrored.chunkPartners[at(c)]; g < mirrored.chunkPartners[at(c + 1)]; ++g) {
      const auto [q0, q1] = mirrored.partnerPairs[at(g)];
      for (Index q = q0; q < q1; ++q) {
        const MirroredPairs::Pair& pair = mirrored.pairs[at(mirrored.partnerOrder[at(q)])];
        const double* col = buffer.data() + 3 * pair.column;
        const Index s0 = tree.patchBegin[at(pair.partner)], s1 = tree.patchEnd[at(pair.partner)];
        for (Index r = s0; r < s1; ++r) {
          for (int ch = 0; ch < 3; ++ch) out(r, ch) += col[3 * (r - s0) + ch];
        }
      }
    }
  }
}

template void applyMirrored(const MirroredPairs&, const BoxTree&, const PointCloud<float>&,
                            const SourceWeights<float>&, RgbField&, std::vector<double>&);
template void applyMirrored(const MirroredPairs&, const BoxTree&, const PointCloud<double>&,
                            const SourceWeights<double>&, RgbField&, std::vector<double>&);

}  // namespace radfmm
