/// @file mpi_communicator.cpp
/// The solver's Communicator over MPI.

#include "engine/mpi/mpi_communicator.hpp"

#include <cstdlib>
#include <numeric>
#include <stdexcept>
#include <string>

#include <mpi.h>

namespace gbm::mpi {

namespace {

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

std::vector<int> displacements(std::span<const int> counts) {
  std::vector<int> d(counts.size(), 0);
  for (std::size_t k = 1; k < counts.size(); ++k) d[k] = d[k - 1] + counts[k - 1];
  return d;
}

class World final : public solver::Communicator {
 public:
  World() {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  }
  ~World() override {
    if (graph_ != MPI_COMM_NULL) MPI_Comm_free(&graph_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void set_neighbours(const std::vector<int>& neighbours) override {
    if (graph_ != MPI_COMM_NULL) MPI_Comm_free(&graph_);
    neighbours_ = static_cast<int>(neighbours.size());
    // Ranks are kept as they are (reorder = 0): the neighbour order is the solver's.
    check(MPI_Dist_graph_create_adjacent(MPI_COMM_WORLD, neighbours_, neighbours.data(),
                                         MPI_UNWEIGHTED, neighbours_, neighbours.data(),
                                         MPI_UNWEIGHTED, MPI_INFO_NULL, 0, &graph_),
          "MPI_Dist_graph_create_adjacent");
  }
  void exchange(std::span<const double> send, std::span<const int> send_counts,
                std::span<double> recv, std::span<const int> recv_counts) override {
    if (graph_ == MPI_COMM_NULL) throw std::runtime_error("MPI: exchange before set_neighbours");
    const std::vector<int> sd = displacements(send_counts), rd = displacements(recv_counts);
    check(MPI_Neighbor_alltoallv(send.data(), send_counts.data(), sd.data(), MPI_DOUBLE,
                                 recv.data(), recv_counts.data(), rd.data(), MPI_DOUBLE, graph_),
          "MPI_Neighbor_alltoallv");
  }
  void allgather(std::span<const double> mine, std::vector<double>& all,
                 std::vector<int>& counts) override {
    const int n = static_cast<int>(mine.size());
    counts.assign(static_cast<std::size_t>(size_), 0);
    check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "MPI_Allgather");
    all.resize(static_cast<std::size_t>(std::accumulate(counts.begin(), counts.end(), 0L)));
    allgather_known(mine, all, counts);
  }
  void allgather_known(std::span<const double> mine, std::span<double> all,
                       std::span<const int> counts) override {
    const std::vector<int> d = displacements(counts);
    check(MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(),
                         counts.data(), d.data(), MPI_DOUBLE, MPI_COMM_WORLD),
          "MPI_Allgatherv");
  }

 private:
  int rank_ = 0, size_ = 1, neighbours_ = 0;
  MPI_Comm graph_ = MPI_COMM_NULL;
};

}  // namespace

Session::Session(int* argc, char*** argv) {
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: the library gives no MPI_THREAD_SERIALIZED");
  }
}

Session::~Session() {
  MPI_Finalize();
}

int Session::rank() const {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int Session::size() const {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

void Session::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

std::unique_ptr<solver::Communicator> world() {
  return std::make_unique<World>();
}

}  // namespace gbm::mpi
