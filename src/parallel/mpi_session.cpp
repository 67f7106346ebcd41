#include "parallel/mpi_session.hpp"

#include <mpi.h>

#include <cstdlib>
#include <stdexcept>

namespace radfmm {

namespace {

bool initialised = false;
int rank = 0, size = 1;

bool launchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
  if (initialised) throw std::logic_error("MpiSession: one per process");
  if (!launchedByMpi()) return;
  // OpenMP threads inside a rank; only the main thread calls MPI
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  initialised = true;
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    initialised = false;
    throw std::runtime_error("the MPI library cannot run alongside OpenMP threads "
                             "(MPI_THREAD_FUNNELED not provided)");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
}

MpiSession::~MpiSession() {
  if (!initialised) return;
  MPI_Finalize();
  initialised = false;
  rank = 0;
  size = 1;
}

int mpiRank() { return rank; }
int mpiSize() { return size; }

void mpiBarrier() {
  if (initialised) MPI_Barrier(MPI_COMM_WORLD);
}

void mpiAbortIfRanks(int code) {
  if (initialised && size > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

std::string mpiLibraryVersion() {
  char text[MPI_MAX_LIBRARY_VERSION_STRING];
  int length = 0;
  MPI_Get_library_version(text, &length);  // allowed before MPI_Init
  std::string s(text, static_cast<size_t>(length));
  return s.substr(0, s.find_first_of("\n\r"));
}

std::vector<Index> rowStarts(Index n, int ranks) {
  std::vector<Index> starts(static_cast<size_t>(ranks) + 1);
  for (int r = 0; r <= ranks; ++r) starts[static_cast<size_t>(r)] = n * r / ranks;
  return starts;
}

void allgatherRows(RgbField& y, const std::vector<Index>& starts) {
  if (!initialised || size == 1) return;
  if (starts.size() != static_cast<size_t>(size) + 1 || starts.back() != y.rows()) {
    throw std::invalid_argument("allgatherRows: one start per rank and the row count");
  }
  std::vector<int> counts(static_cast<size_t>(size)), displs(static_cast<size_t>(size));
  for (size_t r = 0; r < counts.size(); ++r) {
    counts[r] = static_cast<int>(starts[r + 1] - starts[r]);
    displs[r] = static_cast<int>(starts[r]);
  }
  for (int c = 0; c < 3; ++c) {
    double* column = y.col(c).data();  // column-major: each colour contiguous
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, column, counts.data(), displs.data(),
                   MPI_DOUBLE, MPI_COMM_WORLD);
  }
}

std::vector<double> gatherToRoot(double value) {
  if (!initialised) return {value};
  std::vector<double> all(rank == 0 ? static_cast<size_t>(size) : 0);
  MPI_Gather(&value, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return all;
}

}  // namespace radfmm
