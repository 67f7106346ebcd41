#pragma once
// A gather split over MPI ranks by receiver rows (issue 13, part 4): every
// rank holds the whole scene and x, computes y for its own rows (an operator
// built with that RowRange, methods/direct.hpp), and the rows are exchanged
// after each apply, so that every rank leaves apply() with all of y and
// runs the same Jacobi iteration. Each row is summed by the same code in
// the same order as in one process, so the result is identical to it.
//
// The near-field corrections of the polygon form factor
// (methods/near_field_correction: C and the quadrature band) are built and
// applied for the same rows only, inside op, so setup and apply split
// alike; the metrics sum their pair counts over the ranks and give each
// rank's (rank_near_exact_pairs, ...). The occlusion correction of
// --visibility rays or auto still runs for every row on every rank
// (correct, not split).

#include <memory>
#include <vector>

#include "methods/gather_operator.hpp"

namespace radfmm {

// op computes rows [starts[rank], starts[rank + 1]); starts from rowStarts.
std::unique_ptr<GatherOperator> distributeRows(std::unique_ptr<GatherOperator> op,
                                               std::vector<Index> starts);

}  // namespace radfmm
