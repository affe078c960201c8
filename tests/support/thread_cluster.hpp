#pragma once

// Ranks as threads of one process: a cluster::Cluster whose collectives meet at a barrier, so
// that the studies' split over ranks is tested without MPI (and under the sanitizers).

#include <barrier>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "armctl/cluster/cluster.hpp"

namespace armctl::testing {

class ThreadCluster final : public cluster::Cluster {
 public:
  struct Shared {
    explicit Shared(int ranks) : size(ranks), slots(static_cast<size_t>(ranks)), meet(ranks) {}
    int size;
    std::vector<std::string> slots;
    std::barrier<> meet;
  };

  ThreadCluster(Shared* shared, int rank) : shared_(shared), rank_(rank) {}

  int rank() const override { return rank_; }
  int size() const override { return shared_->size; }

  void Broadcast(std::string* bytes) const override {
    if (root()) shared_->slots[0] = *bytes;
    shared_->meet.arrive_and_wait();
    if (!root()) *bytes = shared_->slots[0];
    shared_->meet.arrive_and_wait();
  }

  std::vector<std::string> Gather(const std::string& bytes) const override {
    shared_->slots[static_cast<size_t>(rank_)] = bytes;
    shared_->meet.arrive_and_wait();
    std::vector<std::string> all;
    if (root()) all = shared_->slots;
    shared_->meet.arrive_and_wait();
    return all;
  }

 private:
  Shared* shared_;
  int rank_;
};

/// Runs body(cluster) on `ranks` threads, one rank each, and rethrows the first failure.
inline void RunRanks(int ranks, const std::function<void(const cluster::Cluster&)>& body) {
  ThreadCluster::Shared shared(ranks);
  std::vector<std::exception_ptr> failures(static_cast<size_t>(ranks));
  {
    std::vector<std::jthread> threads;
    for (int r = 0; r < ranks; ++r) {
      threads.emplace_back([&, r] {
        const ThreadCluster cluster(&shared, r);
        try {
          body(cluster);
        } catch (...) {
          failures[static_cast<size_t>(r)] = std::current_exception();
        }
      });
    }
  }
  for (const auto& f : failures) {
    if (f) std::rethrow_exception(f);
  }
}

}  // namespace armctl::testing
