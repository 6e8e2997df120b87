#pragma once
/// @file mpi_communicator.hpp
/// The solver's Communicator over MPI (Debian's Open MPI), and the MPI session of a process.
/// MPI is used here only; the target exists when the build has GBM_MPI.
///
/// The halo is one MPI_Neighbor_alltoallv over a distributed-graph communicator of the ranks
/// that share sub-contacts; the cycle's agreements and the state's gathering are
/// MPI_Allgather(v) over MPI_COMM_WORLD. The solver calls these from one thread at a time, from
/// whichever oneTBB thread runs its stage, so the session asks for MPI_THREAD_SERIALIZED.

#include <memory>

#include "engine/solver/communicator.hpp"

namespace gbm::mpi {

/// MPI_Init_thread on construction, MPI_Finalize on destruction (once per process).
/// @throws std::runtime_error when MPI cannot give MPI_THREAD_SERIALIZED.
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const;
  int size() const;
  /// Ends every rank of the job (MPI_Abort) with `code`: for an error one rank meets alone.
  [[noreturn]] static void abort(int code);
};

/// True when this process was started by an MPI launcher (mpirun, srun with PMIx): the launcher's
/// variables are set.
bool launched_by_mpirun();

/// A communicator over MPI_COMM_WORLD (the session must live as long as it).
std::unique_ptr<solver::Communicator> world();

}  // namespace gbm::mpi
