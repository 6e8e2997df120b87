#pragma once
/// @file thread_ranks.hpp
/// A Communicator whose ranks are threads of one process, for testing a distributed solver
/// without MPI: each rank posts its message and reads the others' between two barriers, as a
/// neighbourhood exchange and an allgather would deliver them.

#include <algorithm>
#include <barrier>
#include <functional>
#include <memory>
#include <numeric>
#include <thread>
#include <vector>

#include "engine/solver/communicator.hpp"

namespace gbm::testing {

class ThreadRanks {
 public:
  explicit ThreadRanks(int ranks)
      : barrier_(ranks), posts_(ranks), counts_(ranks), neighbours_(ranks) {}
  int size() const { return static_cast<int>(posts_.size()); }

  /// Runs body(communicator of rank r) on a thread per rank and waits for them all.
  void run(const std::function<void(solver::Communicator&)>& body);

 private:
  class Rank;
  std::barrier<> barrier_;
  std::vector<std::vector<double>> posts_;
  std::vector<std::vector<int>> counts_;
  std::vector<std::vector<int>> neighbours_;
};

class ThreadRanks::Rank final : public solver::Communicator {
 public:
  Rank(ThreadRanks& w, int rank) : w_(w), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return w_.size(); }
  void set_neighbours(const std::vector<int>& neighbours) override {
    w_.neighbours_[rank_] = neighbours;
    w_.barrier_.arrive_and_wait();
  }
  void exchange(std::span<const double> send, std::span<const int> send_counts,
                std::span<double> recv, std::span<const int> recv_counts) override {
    w_.posts_[rank_].assign(send.begin(), send.end());
    w_.counts_[rank_].assign(send_counts.begin(), send_counts.end());
    w_.barrier_.arrive_and_wait();
    const auto& mine = w_.neighbours_[rank_];
    std::size_t at = 0;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      const int s = mine[k];
      const auto& theirs = w_.neighbours_[s];
      const std::size_t j =
          static_cast<std::size_t>(std::find(theirs.begin(), theirs.end(), rank_) - theirs.begin());
      if (j == theirs.size()) throw std::runtime_error("thread ranks: not a neighbour back");
      const std::size_t from = static_cast<std::size_t>(
          std::accumulate(w_.counts_[s].begin(), w_.counts_[s].begin() + j, 0));
      if (w_.counts_[s][j] != recv_counts[k])
        throw std::runtime_error("thread ranks: rank " + std::to_string(s) + " sends " +
                                 std::to_string(w_.counts_[s][j]) + " doubles, rank " +
                                 std::to_string(rank_) + " expects " +
                                 std::to_string(recv_counts[k]));
      std::copy_n(w_.posts_[s].begin() + from, recv_counts[k], recv.begin() + at);
      at += static_cast<std::size_t>(recv_counts[k]);
    }
    w_.barrier_.arrive_and_wait();
  }
  void allgather(std::span<const double> mine, std::vector<double>& all,
                 std::vector<int>& counts) override {
    w_.posts_[rank_].assign(mine.begin(), mine.end());
    w_.barrier_.arrive_and_wait();
    all.clear();
    counts.clear();
    for (const auto& p : w_.posts_) {
      all.insert(all.end(), p.begin(), p.end());
      counts.push_back(static_cast<int>(p.size()));
    }
    w_.barrier_.arrive_and_wait();
  }
  void allgather_known(std::span<const double> mine, std::span<double> all,
                       std::span<const int> counts) override {
    std::vector<double> v;
    std::vector<int> n;
    allgather(mine, v, n);
    if (!std::equal(n.begin(), n.end(), counts.begin()))
      throw std::runtime_error("thread ranks: gathered counts differ from the known ones");
    std::copy(v.begin(), v.end(), all.begin());
  }

 private:
  ThreadRanks& w_;
  int rank_;
};

inline void ThreadRanks::run(const std::function<void(solver::Communicator&)>& body) {
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(posts_.size());
  for (int r = 0; r < size(); ++r) {
    threads.emplace_back([this, r, &body, &errors] {
      Rank rank(*this, r);
      try {
        body(rank);
      } catch (...) {
        errors[r] = std::current_exception();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace gbm::testing
