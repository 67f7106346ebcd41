#pragma once
// The per-patch result file: a header and one row per patch in id order
//   id,cx,cy,cz,nx,ny,nz,area,rho_r,rho_g,rho_b,e_r,e_g,e_b,r_r,r_g,r_b
// whatever the method, so that results of different methods compare row
// by row.

#include <filesystem>
#include <vector>

#include "scene/patches.hpp"

namespace radfmm {

void writeResultCsv(const std::filesystem::path& out, const Patches& patches,
                    const RgbField& radiosity);

struct ResultTable {
  std::vector<long> id;  // #N
  Vec3Field centre;      // #N by 3
  RgbField radiosity;    // #N by 3
};

// Reads the columns id, cx, cy, cz, r_r, r_g, r_b (others are ignored);
// errors name the file and line.
ResultTable readResultCsv(const std::filesystem::path& file);

}  // namespace radfmm
