#pragma once
// The stored visibility correction C (methods/visibility_correction.hpp,
// methods/block_visibility_correction.hpp) in compressed rows.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

// C in compressed rows: row i's entries are column[start[i] .. start[i+1]).
struct CorrectionRows {
  std::vector<std::int64_t> start;  // #N + 1
  std::vector<int> column;
  std::vector<double> value;

  Index nonZeros() const { return static_cast<Index>(value.size()); }
  std::size_t bytes() const {
    return start.size() * sizeof(std::int64_t) + column.size() * sizeof(int) +
           value.size() * sizeof(double);
  }
  // y += C x, x and y #N by 3; threaded over rows.
  void addProduct(const RgbField& x, RgbField& y) const;
};

}  // namespace radfmm
