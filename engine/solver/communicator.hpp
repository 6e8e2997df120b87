#pragma once
/// @file communicator.hpp
/// What a solver spread over ranks (Solver::distribute) needs from its message layer, and the
/// one-process layer. The MPI layer is engine/mpi (built with GBM_MPI); the solver sees only
/// this interface, so it builds and is tested without MPI.
///
/// Every message is doubles: the halo's positions, increments and forces, and the few integers
/// a cycle agrees on (grid point and sub-contact ids below 2^53, exact in a double).

#include <memory>
#include <span>
#include <vector>

namespace gbm::solver {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Fixes the ranks this one exchanges halos with (ascending, itself excluded; the same ranks
  /// send and receive). Collective: every rank calls it once before exchange.
  virtual void set_neighbours(const std::vector<int>& neighbours) = 0;
  /// One halo exchange over the neighbours: send_counts[k] doubles of `send` (consecutive, in
  /// neighbour order) to neighbour k, recv_counts[k] into `recv` from it. Collective over the
  /// neighbourhood.
  virtual void exchange(std::span<const double> send, std::span<const int> send_counts,
                        std::span<double> recv, std::span<const int> recv_counts) = 0;
  /// Every rank's `mine` to every rank, concatenated in rank order; `counts` gets each rank's
  /// length. Collective.
  virtual void allgather(std::span<const double> mine, std::vector<double>& all,
                         std::vector<int>& counts) = 0;
  /// The same when every rank knows every rank's length (counts[r]), without sending them.
  virtual void allgather_known(std::span<const double> mine, std::span<double> all,
                               std::span<const int> counts) = 0;
};

/// One process: rank 0 of 1, with nothing to exchange.
class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void set_neighbours(const std::vector<int>&) override {}
  void exchange(std::span<const double>, std::span<const int>, std::span<double>,
                std::span<const int>) override {}
  void allgather(std::span<const double> mine, std::vector<double>& all,
                 std::vector<int>& counts) override {
    all.assign(mine.begin(), mine.end());
    counts.assign(1, static_cast<int>(mine.size()));
  }
  void allgather_known(std::span<const double> mine, std::span<double> all,
                       std::span<const int>) override {
    std::copy(mine.begin(), mine.end(), all.begin());
  }
};

}  // namespace gbm::solver
