#pragma once
// A gather split over MPI ranks by receiver rows (issue 13, part 4): every
// rank holds the whole scene and x, computes y for its own rows (an operator
// built with that RowRange, methods/direct.hpp), and the rows are exchanged
// after each apply, so that every rank leaves apply() with all of y and
// runs the same Jacobi iteration. Each row is summed by the same code in
// the same order as in one process, so the result is identical to it.
//
// The near-field corrections added on top (methods/near_field_correction)
// still run for every row on every rank: correct, but not split (their cost
// is the band's, about as much as the point sum at N = 2e4 with the default
// rule; the point rule splits completely).

#include <memory>
#include <vector>

#include "methods/gather_operator.hpp"

namespace radfmm {

// op computes rows [starts[rank], starts[rank + 1]); starts from rowStarts.
std::unique_ptr<GatherOperator> distributeRows(std::unique_ptr<GatherOperator> op,
                                               std::vector<Index> starts);

}  // namespace radfmm
