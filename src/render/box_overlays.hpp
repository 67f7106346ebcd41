#pragma once
// Overlays of the box methods' structures (method.md, sections 2-3):
//  - the wireframe of the non-empty boxes of the K^3 grid (the seed's
//    Figure 3);
//  - one box with one of its four surfaces, S-proxy, S-check, R-proxy or
//    R-check, for a choice of strategy (the seed's Figures 4 to 7).
// The grid and the surfaces are built exactly as the methods build them
// (methods/box_layout.hpp, surfaces/box_surfaces.hpp: kernel frame, then
// mapped back to world coordinates), so the picture is what a solve uses.
//
// How a surface is drawn:
//  - subset strategies: the chosen patches filled with kPickColour, the
//    rest of the box's patches in their own colour;
//  - icosahedral surfaces: the edges of their triangles and each triangle's
//    normal as a short line (showing whether it faces the box or away);
//  - icosa-xyz: the location sphere's edges faint, and at each location its
//    three triangles as small tiles (8% of the location's area,
//    coloured by axis: x red, y green, z blue) with their normals.
// Only the box's own patches are drawn, or with `context` the whole scene,
// everything outside the box dimmed to kContextBrightness.

#include <optional>
#include <string>

#include "render/overlay.hpp"
#include "scene/patches.hpp"
#include "surfaces/surface_options.hpp"

namespace radfmm {

inline const Vec3 kBoxLineColour(0.0, 0.85, 1.0);     // box wireframes: cyan
inline const Vec3 kSurfaceLineColour(1.0, 0.8, 0.0);  // icosahedral edges and normals: amber
inline const Vec3 kPickColour(1.0, 0.0, 1.0);         // subset picks: magenta
inline constexpr double kContextBrightness = 0.35;

// The 12 edges of every non-empty box's cube, each shared edge once.
Overlay boxGridOverlay(const Patches& patches, int k);

enum class BoxSurfaceKind { SProxy, SCheck, RProxy, RCheck };

// "s-proxy" | "s-check" | "r-proxy" | "r-check"; otherwise an InputError
// naming `option`.
BoxSurfaceKind parseBoxSurfaceKind(const std::string& name, const char* option);
const char* boxSurfaceName(BoxSurfaceKind kind);

struct BoxSurfaceView {
  Overlay overlay;
  int box = 0;           // index among the non-empty boxes
  Index boxPatches = 0;  // patches in it
  Index triangles = 0;   // of the surface
  std::string strategy;  // its strategy's CLI name
  // A sphere holding the box and the surface, for a framing camera (world).
  Vec3 focusCentre = Vec3::Zero();
  double focusRadius = 1.0;
};

// The box holding the patch whose centre is nearest `near` (world), or
// without it the box with the most patches (the lowest index on ties).
BoxSurfaceView boxSurfaceView(const Patches& patches, int k, const std::optional<Vec3>& near,
                              BoxSurfaceKind kind, const SurfaceOptions& options,
                              bool context = false);

}  // namespace radfmm
