// mlfmm's passes over its lists, one apply (methods/mlfmm_operator.hpp).

#include <omp.h>

#include <algorithm>

#include "methods/mlfmm_operator.hpp"

namespace radfmm {

template <typename Real>
void MlfmmOperator<Real>::apply(const RgbField& x, RgbField& y) {
  stages_.clear();
  const Index n = cloud_.size();
  const BoxTree& t = split_.tree;
  Timer timer;
  RgbField xs(n, 3);
  for (Index r = 0; r < n; ++r) xs.row(r) = x.row(t.order[static_cast<size_t>(r)]);
  setWeights(cloud_, xs, weights_);
  RgbField ys = RgbField::Zero(n, 3);

  gatherList(cloud_, patchRows_, directTargets_, cloud_, weights_, directSources_, ys);
  for (const InPlaneRun& run : inPlane_) {
    gatherList(cloud_, patchRows_, run.targets, cloud_, weights_, run.sources, ys, run.plane);
  }
  if (!directPointTargets_.empty()) {
    gatherList(cloud_, patchRows_, directPointTargets_, pointCloud_, weights_, directPointSources_,
               ys);
  }
  lap("P2P", timer);
  if (multipoleNodes_ > 0) {
    p2m();
    lap("P2M", timer);
    m2m();
    lap("M2M", timer);
  }
  if (localNodes_ > 0) {
    m2l();
    lap("M2L", timer);
    p2l();
    lap("P2L", timer);
    l2l();
    lap("L2L", timer);
    l2p(ys);
    lap("L2P", timer);
  }
  if (!m2pTargets_.empty()) {
    m2p(ys);
    lap("M2P", timer);
  }
  y.resize(n, 3);
  for (Index r = 0; r < n; ++r) y.row(t.order[static_cast<size_t>(r)]) = ys.row(r);
  // The largest error the admitted mixed pairs can have caused, for this x
  if (budget_) {
    lastMixedBound_ = budget_->realisedBound(xs);
    lap("mixed-bound", timer);
  }
}

template <typename Real>
void MlfmmOperator<Real>::p2m() {
  overLeaves(p2mLeaves_, cloud_.hasMoments(),
             [&](int leaf, Index r0, Index rows, const RowWeights& w, Values& q) {
               q.resize(rows, 9);
               Block to(multipole(leaf), points_, 9);
               if (isPlanar(leaf)) {
                 // M = n (x) W^T c: a third of the product
                 for (Index r = 0; r < rows; ++r) {
                   const auto i = static_cast<size_t>(r0 + r);
                   q(r, 0) = weights_.r[i], q(r, 1) = weights_.g[i], q(r, 2) = weights_.b[i];
                 }
                 Eigen::Matrix<Real, Eigen::Dynamic, 3> m(points_, 3);
                 if (flat_.flat(leaf)) {
                   // The rows' sums of p^2 (3 p^2) weights, expanded along the flat axis
                   const Eigen::Matrix<Real, Eigen::Dynamic, 3> sums =
                       w.transpose() * q.leftCols(3);
                   expandFlat<Real>(basis_, flat_.axis[at(leaf)], flat_.xi[at(leaf)],
                                    cloud_.hasMoments(), sums, m);
                 } else {
                   m.noalias() = w.transpose() * q.leftCols(3);
                 }
                 to = normalOuter(leaf, m);
                 return;
               }
               for (Index r = 0; r < rows; ++r) {
                 const auto i = static_cast<size_t>(r0 + r);
                 const Real n[3] = {cloud_.nx[i], cloud_.ny[i], cloud_.nz[i]};
                 const Real c[3] = {weights_.r[i], weights_.g[i], weights_.b[i]};
                 for (int ch = 0; ch < 3; ++ch) {
                   for (int d = 0; d < 3; ++d) q(r, 3 * ch + d) = c[ch] * n[d];
                 }
               }
               to.noalias() = w.transpose() * q;
             });
}

template <typename Real>
template <typename B>
Eigen::Matrix<Real, Eigen::Dynamic, 3> MlfmmOperator<Real>::normalDot(int node,
                                                                      const B& block) const {
  const Vec3& n = planar_.normal[at(node)];
  Eigen::Matrix<Real, Eigen::Dynamic, 3> out(points_, 3);
  for (int ch = 0; ch < 3; ++ch) {
    out.col(ch) = static_cast<Real>(n[0]) * block.col(3 * ch) +
                  static_cast<Real>(n[1]) * block.col(3 * ch + 1) +
                  static_cast<Real>(n[2]) * block.col(3 * ch + 2);
  }
  return out;
}

template <typename Real>
Eigen::Matrix<Real, Eigen::Dynamic, 9> MlfmmOperator<Real>::normalOuter(
    int node, const Eigen::Matrix<Real, Eigen::Dynamic, 3>& m) const {
  const Vec3& n = planar_.normal[at(node)];
  Eigen::Matrix<Real, Eigen::Dynamic, 9> out(points_, 9);
  for (int ch = 0; ch < 3; ++ch) {
    for (int d = 0; d < 3; ++d) out.col(3 * ch + d) = static_cast<Real>(n[d]) * m.col(ch);
  }
  return out;
}

template <typename Real>
template <class Body>
void MlfmmOperator<Real>::overLeaves(const std::vector<int>& leaves, bool moments, Body body) {
  const BoxTree& t = split_.tree;
  const auto count = static_cast<Index>(leaves.size());
#pragma omp parallel
  {
    RowWeights w;
    Values scratch;
    LeafRows<Real> rows;
    std::vector<Real> axes;
#pragma omp for schedule(dynamic, 4)
    for (Index k = 0; k < count; ++k) {
      const int leaf = leaves[static_cast<size_t>(k)];
      const Index r0 = t.patchBegin[at(leaf)];
      leafWeights(leaf, moments, rows, axes, w);
      body(leaf, r0, t.patchEnd[at(leaf)] - r0, w, scratch);
    }
  }
}

template <typename Real>
void MlfmmOperator<Real>::leafWeights(int leaf, bool moments, LeafRows<Real>& rows,
                                      std::vector<Real>& axes, RowWeights& out) const {
  const BoxTree& t = split_.tree;
  const auto u = at(leaf);
  const Index r0 = t.patchBegin[u], n = t.patchEnd[u] - r0;
  const double inv = 1.0 / t.halfWidth[u];
  const Real* xyz[3] = {cloud_.x.data(), cloud_.y.data(), cloud_.z.data()};
  for (int k = 0; k < 3; ++k) {
    std::vector<Real>& xi = rows.xi[at(k)];
    xi.resize(static_cast<size_t>(n));
    const double c = t.centre[u][k];
    for (Index r = 0; r < n; ++r) {
      xi[static_cast<size_t>(r)] = std::clamp(
          static_cast<Real>((static_cast<double>(xyz[k][static_cast<size_t>(r0 + r)]) - c) * inv),
          Real(-1), Real(1));
    }
  }
  // M / h^2, halved: the Hessian's factor in the cell's units
  const Real h2 = static_cast<Real>(0.5 * inv * inv);
  rows.moments = moments;
  for (size_t e = 0; e < 6; ++e) {
    rows.m[e].resize(moments ? static_cast<size_t>(n) : 0);
    for (Index r = 0; moments && r < n; ++r) {
      rows.m[e][static_cast<size_t>(r)] = h2 * cloud_.moment[e][static_cast<size_t>(r0 + r)];
    }
  }
  leafRowWeights(basis_, rows, flat_.flat(leaf) ? flat_.axis[u] : -1, axes, out);
}

template <typename Real>
void MlfmmOperator<Real>::m2m() {
  const BoxTree& t = split_.tree;
  for (int level = split_.depth; level >= 0; --level) {
    const auto& nodes = m2mLevels_[at(level)];
    const auto count = static_cast<Index>(nodes.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (Index k = 0; k < count; ++k) {
      const int node = nodes[static_cast<size_t>(k)];
      Block parent(multipole(node), points_, 9);
      parent.setZero();
      const int c0 = t.childBegin[at(node)], c1 = t.childEnd[at(node)];
      bool planar = isPlanar(node);
      for (int c = c0; planar && c < c1; ++c) planar = isPlanar(c);
      if (!planar) {
        for (int c = c0; c < c1; ++c) {
          parent.noalias() += m2m_[at(octant_[at(c)])] * Block(multipole(c), points_, 9);
        }
        continue;
      }
      // A planar node's multipole is n (x) m (as P2M makes it), its
      // children's too: M2M on the children's m = n_c . M_c, a third of
      // the product (exact to the normals' tolerance)
      Eigen::Matrix<Real, Eigen::Dynamic, 3> m =
          Eigen::Matrix<Real, Eigen::Dynamic, 3>::Zero(points_, 3);
      for (int c = c0; c < c1; ++c) {
        m.noalias() += m2m_[at(octant_[at(c)])] * normalDot(c, Block(multipole(c), points_, 9));
      }
      parent = normalOuter(node, m);
    }
  }
}

template <typename Real>
void MlfmmOperator<Real>::m2l() {
  std::fill(locals_.begin(), locals_.end(), Real(0));
  if (perOffset_) perOffset_->apply(multipoles_.data(), mSlot_, locals_.data(), lSlot_);
  const char* covered = perOffset_ ? perOffset_->covered().data() : nullptr;
  const auto count = static_cast<Index>(farTargets_.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (Index k = 0; k < count; ++k) {
    const int target = farTargets_[static_cast<size_t>(k)];
    const Index first = lists_.far.begin[static_cast<size_t>(target)];
    const auto sources = lists_.far.of(target);
    for (size_t j = 0; j < sources.size(); ++j) {
      if (!covered || !covered[static_cast<size_t>(first) + j]) m2lPair(target, sources[j]);
    }
  }
}

template <typename Real>
void MlfmmOperator<Real>::m2lPair(int target, int source) {
  const BoxTree& t = split_.tree;
  const UnitGrid<Real> grid = unit_.view();
  m2lOnTheFly(grid, t.centre[at(source)] - t.centre[at(target)],
              static_cast<Real>(t.halfWidth[at(source)]),
              static_cast<Real>(t.halfWidth[at(target)]), multipole(source), local(target));
}

template <typename Real>
void MlfmmOperator<Real>::p2l() {
  const BoxTree& t = split_.tree;
  const int points = points_;
  // The sources, read by every target's loop
  const Real* __restrict sx = cloud_.x.data();
  const Real* __restrict sy = cloud_.y.data();
  const Real* __restrict sz = cloud_.z.data();
  const Real* __restrict snx = cloud_.nx.data();
  const Real* __restrict sny = cloud_.ny.data();
  const Real* __restrict snz = cloud_.nz.data();
  const Real* __restrict wr = weights_.r.data();
  const Real* __restrict wg = weights_.g.data();
  const Real* __restrict wb = weights_.b.data();
  const auto count = static_cast<Index>(p2lTargets_.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (Index k = 0; k < count; ++k) {
    const int target = p2lTargets_[static_cast<size_t>(k)];
    Real* __restrict l = local(target);
    const auto u = at(target);
    const Real ht = static_cast<Real>(t.halfWidth[u]);
    for (int source : lists_.p2l.of(target)) {
      const Index j0 = t.patchBegin[at(source)], j1 = t.patchEnd[at(source)];
      for (int a = 0; a < points; ++a) {
        const Real xa = static_cast<Real>(t.centre[u][0]) + ht * unit_.axes[0][at(a)];
        const Real ya = static_cast<Real>(t.centre[u][1]) + ht * unit_.axes[1][at(a)];
        const Real za = static_cast<Real>(t.centre[u][2]) + ht * unit_.axes[2][at(a)];
        Real l0 = 0, l1 = 0, l2 = 0, l3 = 0, l4 = 0, l5 = 0, l6 = 0, l7 = 0, l8 = 0;
#pragma omp simd reduction(+ : l0, l1, l2, l3, l4, l5, l6, l7, l8)
        for (Index j = j0; j < j1; ++j) {
          const Real dx = sx[j] - xa, dy = sy[j] - ya, dz = sz[j] - za;
          const Real r2 = dx * dx + dy * dy + dz * dz;
          const Real nd = (dx * snx[j] + dy * sny[j] + dz * snz[j]) / (r2 * r2);
          const Real s0 = nd * wr[j], s1 = nd * wg[j], s2 = nd * wb[j];
          l0 += dx * s0;
          l1 += dy * s0;
          l2 += dz * s0;
          l3 += dx * s1;
          l4 += dy * s1;
          l5 += dz * s1;
          l6 += dx * s2;
          l7 += dy * s2;
          l8 += dz * s2;
        }
        const Real sums[9] = {l0, l1, l2, l3, l4, l5, l6, l7, l8};
        for (int comp = 0; comp < 9; ++comp) l[comp * points + a] += sums[comp];
      }
    }
  }
}

template <typename Real>
void MlfmmOperator<Real>::m2p(RgbField& ys) {
  const BoxTree& t = split_.tree;
  const int points = points_;
  const Real* __restrict ux = unit_.axes[0].data();
  const Real* __restrict uy = unit_.axes[1].data();
  const Real* __restrict uz = unit_.axes[2].data();
  const auto count = static_cast<Index>(m2pTargets_.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (Index k = 0; k < count; ++k) {
    const int target = m2pTargets_[static_cast<size_t>(k)];
    for (Index r = t.patchBegin[at(target)]; r < t.patchEnd[at(target)]; ++r) {
      const auto i = static_cast<size_t>(r);
      double acc[3] = {0, 0, 0};
      for (int source : lists_.m2p.of(target)) {
        const Real* __restrict m = multipole(source);
        const auto u = at(source);
        const Real hs = static_cast<Real>(t.halfWidth[u]);
        const Real ox = static_cast<Real>(t.centre[u][0]) - cloud_.x[i];
        const Real oy = static_cast<Real>(t.centre[u][1]) - cloud_.y[i];
        const Real oz = static_cast<Real>(t.centre[u][2]) - cloud_.z[i];
        const Real nx = cloud_.nx[i], ny = cloud_.ny[i], nz = cloud_.nz[i];
        Real c0 = 0, c1 = 0, c2 = 0;
#pragma omp simd reduction(+ : c0, c1, c2)
        for (int b = 0; b < points; ++b) {
          const Real dx = ox + hs * ux[b], dy = oy + hs * uy[b], dz = oz + hs * uz[b];
          const Real r2 = dx * dx + dy * dy + dz * dz;
          const Real nd = (nx * dx + ny * dy + nz * dz) / (r2 * r2);
          c0 += nd * (dx * m[b] + dy * m[points + b] + dz * m[2 * points + b]);
          c1 += nd * (dx * m[3 * points + b] + dy * m[4 * points + b] + dz * m[5 * points + b]);
          c2 += nd * (dx * m[6 * points + b] + dy * m[7 * points + b] + dz * m[8 * points + b]);
        }
        acc[0] += c0;
        acc[1] += c1;
        acc[2] += c2;
      }
      for (int ch = 0; ch < 3; ++ch) ys(r, ch) -= acc[ch];
    }
  }
}

template <typename Real>
void MlfmmOperator<Real>::l2l() {
  const BoxTree& t = split_.tree;
  for (int level = 1; level <= split_.depth; ++level) {
    const auto& nodes = l2lLevels_[at(level)];
    const auto count = static_cast<Index>(nodes.size());
#pragma omp parallel for schedule(dynamic, 4)
    for (Index k = 0; k < count; ++k) {
      const int node = nodes[static_cast<size_t>(k)];
      const Block parent(local(t.parent[at(node)]), points_, 9);
      Block to(local(node), points_, 9);
      if (!isPlanar(node)) {
        to.noalias() += m2m_[at(octant_[at(node)])].transpose() * parent;
        continue;
      }
      // Of a planar node's local (and its descendants', planar with the
      // same normal) only n . L is read (L2P; L2L commutes with n .), so
      // it takes n (x) (L2L of n . L): a third of the product
      const Eigen::Matrix<Real, Eigen::Dynamic, 3> l =
          m2m_[at(octant_[at(node)])].transpose() * normalDot(node, parent);
      to += normalOuter(node, l);
    }
  }
}

template <typename Real>
void MlfmmOperator<Real>::l2p(RgbField& ys) {
  // The receivers are points: no moments
  overLeaves(
      l2pLeaves_, false, [&](int leaf, Index r0, Index rows, const RowWeights& w, Values& v) {
        const Block local(this->local(leaf), points_, 9);
        if (isPlanar(leaf)) {
          // n . (W L) = W (n . L): a third of the product
          const Eigen::Matrix<Real, Eigen::Dynamic, 3> ln = normalDot(leaf, local);
          v.resize(rows, 9);
          if (flat_.flat(leaf)) {
            // Contracted along the flat axis once, then p^2 weights a row
            Eigen::Matrix<Real, Eigen::Dynamic, 3> lk(basis_.order() * basis_.order(), 3);
            contractFlat<Real>(basis_, flat_.axis[at(leaf)], flat_.xi[at(leaf)], ln, lk);
            v.leftCols(3).noalias() = w * lk;
          } else {
            v.leftCols(3).noalias() = w * ln;
          }
          for (Index r = 0; r < rows; ++r) {
            for (int ch = 0; ch < 3; ++ch) ys(r0 + r, ch) -= static_cast<double>(v(r, ch));
          }
          return;
        }
        v.noalias() = w * local;
        for (Index r = 0; r < rows; ++r) {
          const auto i = static_cast<size_t>(r0 + r);
          const Real n[3] = {cloud_.nx[i], cloud_.ny[i], cloud_.nz[i]};
          for (int ch = 0; ch < 3; ++ch) {
            ys(r0 + r, ch) -= static_cast<double>(n[0] * v(r, 3 * ch) + n[1] * v(r, 3 * ch + 1) +
                                                  n[2] * v(r, 3 * ch + 2));
          }
        }
      });
}

template <typename Real>
void MlfmmOperator<Real>::lap(const char* stage, Timer& timer) {
  stages_.push_back({stage, timer.seconds()});
  timer.restart();
}

template void MlfmmOperator<float>::apply(const RgbField&, RgbField&);
template void MlfmmOperator<double>::apply(const RgbField&, RgbField&);

}  // namespace radfmm
