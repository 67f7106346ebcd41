#pragma once
// The process's place among MPI ranks (issue 13). Started by a launcher
// (Open MPI's mpirun, or srun and other PMI/PMIx launchers), radfmm
// initialises MPI and learns its rank; started on its own it is rank 0 of 1
// and never calls MPI_Init, so one binary runs either way, and a plain run
// pays nothing for the MPI build.

#include <string>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

class MpiSession {
 public:
  // MPI_Init when the environment names a launcher (OMPI_COMM_WORLD_SIZE,
  // PMIX_RANK or PMI_RANK); at most one session per process.
  MpiSession(int& argc, char**& argv);
  ~MpiSession();  // MPI_Finalize if initialised
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// This process's rank and the number of ranks: 0 and 1 without MPI.
int mpiRank();
int mpiSize();

// Waits for every rank (nothing without MPI).
void mpiBarrier();

// Ends every rank of the job with `code` (MPI_Abort) when there are
// several: an error on one rank must not leave the others waiting in a
// collective. Returns without MPI.
void mpiAbortIfRanks(int code);

// The MPI library's own version line ("Open MPI v4.1.4, ..."), first line only.
std::string mpiLibraryVersion();

// Rows [starts[r], starts[r + 1]) of y belong to rank r; on return every
// rank holds every rank's rows (MPI_Allgatherv per colour column). starts
// has mpiSize() + 1 entries, starts.back() == y.rows().
void allgatherRows(RgbField& y, const std::vector<Index>& starts);

// value of every rank, on rank 0 (elsewhere: empty).
std::vector<double> gatherToRoot(double value);

// The balanced contiguous split of n rows over `ranks` ranks (ranks + 1 starts).
std::vector<Index> rowStarts(Index n, int ranks);

}  // namespace radfmm
