#pragma once
// The S- and R-expansions of one box (method.md, section 3), built in setup.
// Each is a set of proxy triangles and the precomputed matrix that turns
// what the expansion stands for into proxy radiosities, Eq. (9) solved by a
// regularised pseudo-inverse.

#include "surfaces/box_surfaces.hpp"
#include "surfaces/fit.hpp"

namespace radfmm {

struct SExpansion {
  Surface proxy;
  // #proxies by #patches of the box: proxy values = proxyFromSources * x_box,
  // i.e. pinv(F(check <- proxy)) * F(check <- patches). Empty when exact.
  Eigen::MatrixXd proxyFromSources;
  // A box with no more patches than P: its patches are its proxies, with
  // their own values (issue 3: "uses them all, exactly").
  bool exact = false;
  FitStats fit;
};

struct RExpansion {
  Surface check;  // where the far field is sampled
  Surface proxy;  // empty when exact
  // #proxies by #checks: proxy values = proxyFromCheck * (far field at checks).
  Eigen::MatrixXd proxyFromCheck;
  // R-check `subset` on a box with no more patches than M: the checks are
  // all of the box's patches in box order, so the far field sampled there is
  // the answer itself and no proxies are fitted.
  bool exact = false;
  FitStats fit;
};

SExpansion makeSExpansion(const BoxPatches& box, const SurfaceOptions& options, double cutoff);
RExpansion makeRExpansion(const BoxPatches& box, const SurfaceOptions& options, double cutoff);

}  // namespace radfmm
