// mlfmm's setup: the tree, the traversal's lists, the plans of the passes
// (methods/mlfmm_operator.hpp).

#include <algorithm>
#include <numbers>
#include <stdexcept>

#include "methods/mlfmm_operator.hpp"

namespace radfmm {

template <typename Real>
MlfmmOperator<Real>::MlfmmOperator(const Patches& patches, const MlfmmOptions& options,
                                   const ShapeFacing* facing)
    : options_((validate(options), options)), basis_(options.order), points_(basis_.points()) {
  // Each setup stage timed by name (parameters' setup_stages)
  Timer timer, stage;
  const KernelFrame frame = kernelFrame(patches);
  const Index n = patches.size();
  Vec3Field centres(n, 3);
  for (Index i = 0; i < n; ++i) {
    centres.row(i) = frame.fromWorld(patches.centre.row(i).transpose()).transpose();
  }
  split_ = normalSplitTree(centres, patches.normal, options_.leafSize, options_.sharedCube);
  setupLap("tree", stage);
  const BoxTree& t = split_.tree;
  boxes_ = nodeBoxes(t, centres, patches.normal);
  const NodeBoxes& boxes = boxes_;
  setupLap("node-boxes", stage);
  if (options_.mixedTolerance > 0.0) {
    const double leaf = options_.leafSize;
    budget_ = std::make_unique<MixedPairBudget>(
        t, boxes, rowPatches(patches, frame, centres), rowBounds(patches), options_.mixedTolerance,
        kMixedCheckLeafPairs * leaf * leaf,
        options_.mixedCheckLeavesPerPatch * leaf * static_cast<double>(n));
  }
  // The shape pairs dropped whole before the traversal (bilinear_self.hpp):
  // each receiver of the shape spends the pair's bound
  if (facing && !facing->droppedSelf.empty()) {
    if (!budget_ || !options_.zeroByShape) {
      throw std::logic_error(
          "mlfmm: shape pairs dropped by a budget (--mixed-tol) or a rule (zero by shape) it "
          "does not have");
    }
    for (const DroppedSelfPair& d : facing->droppedSelf) {
      std::vector<Index> rows;
      for (Index r = 0; r < n; ++r) {
        if (patches.shape[static_cast<size_t>(t.order[static_cast<size_t>(r)])] == d.shape) {
          rows.push_back(r);
        }
      }
      budget_->spendDropped(std::move(rows), d.spend);
    }
    droppedSelf_ = facing->droppedSelf;
  }
  setupLap("mixed-budget", stage);
  if (options_.zeroByShape) {
    byShape_ = std::make_unique<ZeroByShape>(
        zeroByShape(t, patches, facing ? *facing : shapeFacing(patches)));
  }
  setupLap("zero-by-shape", stage);
  // Source moments: each row's size (the moment term's ramp) and each
  // node's least far gap (FarCosts::minFarGap)
  if (options_.sourceMoments) {
    const Eigen::VectorXd size = triangleSizes(patches) / frame.scale;
    rowSize_.resize(static_cast<size_t>(n));
    for (Index r = 0; r < n; ++r) {
      rowSize_[static_cast<size_t>(r)] = size(t.order[static_cast<size_t>(r)]);
    }
    minFarGap_ = nodeMaxima(t, rowSize_);
    for (double& g : minFarGap_) g *= kMomentRampOuter;
  }
  lists_ = dualTreeLists(split_, boxes, options_.theta, points_, farCosts(), budget_.get(),
                         byShape_.get(), options_.mixedOrder);
  if (budget_) budget_->release();
  setupLap("traversal", stage);

  // Patches in tree row order, as the pair loops read them
  Surface s;
  s.centre.resize(n, 3);
  s.normal.resize(n, 3);
  s.area.resize(n);
  for (Index r = 0; r < n; ++r) {
    const Index id = t.order[static_cast<size_t>(r)];
    s.centre.row(r) = centres.row(id);
    s.normal.row(r) = patches.normal.row(id);
    s.area(r) = frame.areaFromWorld(patches.area(id));
  }
  cloud_ = toPointCloud<Real>(s);
  if (options_.sourceMoments) {
    setSecondMoments(cloud_, patches, frame, t.order);
    setMomentRamp(cloud_, rowSize_);
  }
  if (options_.sourceMoments && options_.pointBeyondBand.band > 0.0) carryBand();
  if (options_.planarNodes) {
    planar_ = planarNodes(t, cloud_.nx.data(), cloud_.ny.data(), cloud_.nz.data());
  }
  if (options_.planarNodes && options_.flatLeaves) {
    flat_ = flatLeaves(t, planar_, cloud_.x.data(), cloud_.y.data(), cloud_.z.data());
  }
  patchRows_ = {t.patchBegin, t.patchEnd};
  compileDirect();
  setupLap("direct-lists", stage);
  planFarField();
  setupLap("far-plan", stage);
  planM2l();
  setupLap("m2l-operators", stage);
  setupSeconds_ = timer.seconds();
}

template <typename Real>
PatchGroups MlfmmOperator<Real>::groupsForVisibility() const {
  const BoxTree& t = split_.tree;
  PatchGroups g;
  g.begin.push_back(0);
  for (int node = 0; node < t.nodes(); ++node) {
    for (Index r = t.patchBegin[at(node)]; r < t.patchEnd[at(node)]; ++r) {
      g.ids.push_back(t.order[static_cast<size_t>(r)]);
    }
    g.begin.push_back(static_cast<Index>(g.ids.size()));
  }
  return g;
}

template <typename Real>
FarFieldOcclusionResult MlfmmOperator<Real>::occludeFarField(const FarFieldClassifier& classifier) {
  return occlude(classifier, false);
}

template <typename Real>
FarFieldOcclusionResult MlfmmOperator<Real>::occludeFarFieldByBlocks(
    const FarFieldClassifier& classifier) {
  return occlude(classifier, true);
}

template <typename Real>
RowPatches MlfmmOperator<Real>::rowPatches(const Patches& patches, const KernelFrame& frame,
                                           const Vec3Field& centres) const {
  const BoxTree& t = split_.tree;
  const auto n = static_cast<size_t>(patches.size());
  RowPatches rows;
  for (auto* v : {&rows.x, &rows.y, &rows.z, &rows.nx, &rows.ny, &rows.nz, &rows.areaOverPi}) {
    v->resize(n);
  }
  for (size_t r = 0; r < n; ++r) {
    const Index id = t.order[r];
    rows.x[r] = centres(id, 0);
    rows.y[r] = centres(id, 1);
    rows.z[r] = centres(id, 2);
    rows.nx[r] = patches.normal(id, 0);
    rows.ny[r] = patches.normal(id, 1);
    rows.nz[r] = patches.normal(id, 2);
    rows.areaOverPi[r] = frame.areaFromWorld(patches.area(id)) * std::numbers::inv_pi;
  }
  // The moment rule's terms in the budget's errors (mixed_pairs.hpp)
  if (options_.sourceMoments) {
    for (auto& m : rows.moment) m.resize(n);
    for (size_t r = 0; r < n; ++r) {
      double m[6];
      secondMomentInFrame(patches, frame, t.order[r], m);
      for (size_t e = 0; e < 6; ++e) rows.moment[e][r] = m[e];
    }
  }
  return rows;
}

template <typename Real>
std::vector<double> MlfmmOperator<Real>::rowBounds(const Patches& patches) const {
  const BoxTree& t = split_.tree;
  const std::vector<double> byId = mixedPairWeights(patches, options_.radiosityBound);
  std::vector<double> rows(byId.size());
  for (size_t r = 0; r < rows.size(); ++r) rows[r] = byId[static_cast<size_t>(t.order[r])];
  return rows;
}

template <typename Real>
FarFieldOcclusionResult MlfmmOperator<Real>::occlude(const FarFieldClassifier& classifier,
                                                     bool blocks) {
  // The visibility correction removes the rule's F pair by pair, which the
  // carried band's far field does not hold beyond the edges (band_model.hpp)
  if (!rowReach_.empty()) {
    throw std::logic_error("mlfmm: visibility with the band carried (use BandModel::Sum)");
  }
  Timer timer;
  const long long cap = static_cast<long long>(options_.leafSize) * options_.leafSize;
  const NodePairProof prove = [&](int a, int b) {
    return classifier.culled(a, b)         ? FarClass::Visible
           : classifier.provedHidden(a, b) ? FarClass::Hidden
                                           : FarClass::Partial;
  };
  const NodePairClassifier byRays = [&](int a, int b, FarClassCounts& c) {
    return classifier.classify(a, b, c, cap);
  };
  // Under blocks the proofs, then above the leaves a spread screen of
  // kNodeScreenReceivers segments (visible keeps the expansion, else
  // refine; never hidden); a leaf pair is left to the blocks' screen.
  // Counted as classify counts
  const NodePairClassifier byScreen = [&](int a, int b, FarClassCounts& c) {
    FarClass k = prove(a, b);
    ++c.interactions;
    if (k == FarClass::Visible) ++c.culled;
    if (k == FarClass::Hidden) ++c.hidden, ++c.provedHidden;
    if (k != FarClass::Partial) return k;
    if (!(split_.tree.isLeaf(a) && split_.tree.isLeaf(b))) {
      k = classifier.screenBlock(a, b, c, kNodeScreenReceivers);
    }
    ++(k == FarClass::Visible ? c.visible : c.partial);
    return k;
  };
  const BlockScreen screen = [&](int a, int b, FarClassCounts& c) {
    return classifier.screenBlock(a, b, c);
  };
  OccludedLists o =
      occludeLists(split_, boxes_, std::move(lists_), points_, farCosts(),
                   blocks ? byScreen : byRays, prove, blocks ? screen : BlockScreen{});
  lists_ = std::move(o.lists);
  partition_.reset();  // estimated from the lists: those before were others
  compileDirect();
  planFarField();
  planM2l();
  FarFieldOcclusionResult out;
  out.direct.pairs = std::move(o.pairByPair);
  out.direct.directed = true;
  out.far = o.counts;
  out.sampledBlocks = std::move(o.sampledBlocks);
  out.blocksScreened = o.blocksScreened;
  out.blocksHidden = o.blocksHidden;
  out.blocksVisible = o.blocksVisible;
  out.seconds = timer.seconds();
  farVisibility_ = farClassJson(out.far, out.seconds);
  farVisibility_["refined_node_pairs"] = o.refinedNodePairs;
  farVisibility_["partial_leaf_pairs"] = o.partialLeafPairs;
  farVisibility_["hidden_patch_pairs"] = lists_.hiddenPairs;
  farVisibility_["p2p_entries"] = o.directEntries;
  farVisibility_["p2p_entries_culled"] = o.directCulled;
  farVisibility_["p2p_entries_proved_hidden"] = o.directHidden;
  if (blocks) {
    farVisibility_["blocks_screened"] = out.blocksScreened;
    farVisibility_["blocks_hidden"] = out.blocksHidden;
    farVisibility_["blocks_visible"] = out.blocksVisible;
    farVisibility_["blocks_proved"] = o.blocksProved;
    farVisibility_["blocks_sampled"] = out.sampledBlocks.size();
  }
  return out;
}

template <typename Real>
void MlfmmOperator<Real>::carryBand() {
  rowReach_.resize(rowSize_.size());
  for (size_t r = 0; r < rowSize_.size(); ++r) {
    const double s = rowSize_[r];
    rowReach_[r] = options_.pointBeyondBand.bandAt(s) * s;
  }
  pointCloud_.x = cloud_.x;
  pointCloud_.y = cloud_.y;
  pointCloud_.z = cloud_.z;
  pointCloud_.nx = cloud_.nx;
  pointCloud_.ny = cloud_.ny;
  pointCloud_.nz = cloud_.nz;
  pointCloud_.areaOverPi = cloud_.areaOverPi;
}

template <typename Real>
void MlfmmOperator<Real>::compileDirect() {
  const BoxTree& t = split_.tree;
  directPointSources_.clear();
  directPointEntries_ = 0;
  inPlane_.clear();
  // With moments, the sources in a coordinate plane apart (their own kernel)
  const auto compileMoment = [&](const InteractionList& list) {
    if (!options_.inPlaneP2p || !cloud_.hasMoments() || flat_.empty()) {
      directSources_ = compileList(list, patchRows_);
      return;
    }
    const InPlaneLists split = splitByPlane(list, flat_, planar_);
    directSources_ = compileList(split.general, patchRows_);
    for (const InPlaneList& p : split.planes) {
      inPlane_.push_back({p.plane, compileList(p.list, patchRows_), {}, p.list.entries()});
    }
  };
  if (rowReach_.empty()) {
    compileMoment(lists_.direct);
  } else {
    const SplitDirectList split = splitAtBandEdge(lists_.direct, t, rowReach_);
    compileMoment(split.moment);
    directPointSources_ = compileList(split.point, patchRows_);
    directPointEntries_ = split.point.entries();
  }
  std::vector<std::vector<Ranges>*> compiledLists = {&directSources_, &directPointSources_};
  for (InPlaneRun& run : inPlane_) compiledLists.push_back(&run.sources);
  zeroChunks_ = {};
  if (options_.zeroChunks) {
    Timer timer;
    for (auto* compiled : compiledLists) {
      if (compiled->empty()) continue;
      const ZeroChunkCounts c = dropZeroChunks(cloud_, patchRows_, t.leaves, *compiled);
      zeroChunks_.chunks += c.chunks;
      zeroChunks_.pairs += c.pairs;
    }
    zeroChunksSeconds_ = timer.seconds();
  }
  const auto targetsOf = [&](const std::vector<Ranges>& compiled) {
    std::vector<int> leaves;
    for (int leaf : t.leaves) {
      if (!compiled.empty() && !compiled[static_cast<size_t>(leaf)].empty()) leaves.push_back(leaf);
    }
    return leaves;
  };
  directTargets_ = targetsOf(directSources_);
  directPointTargets_ = targetsOf(directPointSources_);
  for (InPlaneRun& run : inPlane_) run.targets = targetsOf(run.sources);
}

template <typename Real>
void MlfmmOperator<Real>::planFarField() {
  const BoxTree& t = split_.tree;
  const int nodes = t.nodes();
  if (options_.sourceMoments && lists_.p2l.entries() > 0) {
    throw std::logic_error("mlfmm: P2L entries with source moments (FarCosts::p2l is off)");
  }
  // Planned anew after the visibility's refinement changes the lists
  for (auto* v : {&farTargets_, &p2lTargets_, &m2pTargets_, &p2mLeaves_, &l2pLeaves_}) v->clear();
  multipoleNodes_ = localNodes_ = 0;
  std::vector<char> needM(at(nodes), 0), needL(at(nodes), 0);
  for (int target = 0; target < nodes; ++target) {
    const auto far = lists_.far.of(target), m2p = lists_.m2p.of(target),
               p2l = lists_.p2l.of(target);
    if (!far.empty()) farTargets_.push_back(target);
    if (!p2l.empty()) p2lTargets_.push_back(target);
    if (!m2p.empty()) m2pTargets_.push_back(target);
    if (!far.empty() || !p2l.empty()) needL[at(target)] = 1;
    for (int s : far) needM[at(s)] = 1;
    for (int s : m2p) needM[at(s)] = 1;
  }
  // Parents precede children in the forest (breadth first per class)
  for (int node = 0; node < nodes; ++node) {
    const int p = t.parent[at(node)];
    if (p < 0) continue;
    needM[at(node)] |= needM[at(p)];
    needL[at(node)] |= needL[at(p)];
  }
  mSlot_.assign(at(nodes), -1);
  lSlot_.assign(at(nodes), -1);
  octant_.assign(at(nodes), 0);
  m2mLevels_.assign(at(split_.depth) + 1, {});
  l2lLevels_.assign(at(split_.depth) + 1, {});
  for (int node = 0; node < nodes; ++node) {
    const auto u = at(node);
    const int p = t.parent[u];
    if (p >= 0) {
      for (int d = 0; d < 3; ++d) {
        octant_[u] |= (t.centre[u][d] > t.centre[at(p)][d] ? 1 : 0) << (2 - d);
      }
    }
    if (needM[u]) {
      mSlot_[u] = multipoleNodes_++;
      (t.isLeaf(node) ? p2mLeaves_ : m2mLevels_[at(t.level[u])]).push_back(node);
    }
    if (needL[u]) {
      lSlot_[u] = localNodes_++;
      if (p >= 0 && needL[at(p)]) l2lLevels_[at(t.level[u])].push_back(node);
      if (t.isLeaf(node)) l2pLeaves_.push_back(node);
    }
  }
  const auto block = static_cast<size_t>(9 * points_);
  multipoles_.assign(block * static_cast<size_t>(multipoleNodes_), Real(0));
  locals_.assign(block * static_cast<size_t>(localNodes_), Real(0));
  for (int o = 0; o < 8; ++o) m2m_[at(o)] = basis_.childToParent(o).template cast<Real>();
}

template <typename Real>
void MlfmmOperator<Real>::planM2l() {
  perOffset_.reset();
  m2lOffsets_.reset();
  if (options_.m2lPerOffsetMinEntries > 0) {
    perOffset_ = std::make_unique<M2lPerOffset<Real>>(
        split_.tree, lists_.far, basis_, options_.m2lPerOffsetMinEntries, options_.m2lRankTolerance,
        options_.m2lBySymmetry, options_.m2lTaskEntries, planar_);
  }
}

template <typename Real>
void MlfmmOperator<Real>::setupLap(const char* name, Timer& timer) {
  setupStages_.push_back({name, timer.seconds()});
  timer.restart();
}

template MlfmmOperator<float>::MlfmmOperator(const Patches&, const MlfmmOptions&,
                                             const ShapeFacing*);
template PatchGroups MlfmmOperator<float>::groupsForVisibility() const;
template FarFieldOcclusionResult MlfmmOperator<float>::occludeFarField(const FarFieldClassifier&);
template FarFieldOcclusionResult MlfmmOperator<float>::occludeFarFieldByBlocks(
    const FarFieldClassifier&);
template MlfmmOperator<double>::MlfmmOperator(const Patches&, const MlfmmOptions&,
                                              const ShapeFacing*);
template PatchGroups MlfmmOperator<double>::groupsForVisibility() const;
template FarFieldOcclusionResult MlfmmOperator<double>::occludeFarField(const FarFieldClassifier&);
template FarFieldOcclusionResult MlfmmOperator<double>::occludeFarFieldByBlocks(
    const FarFieldClassifier&);

}  // namespace radfmm
