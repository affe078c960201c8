#include "armctl/cluster/cluster.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <optional>
#include <thread>

#include "armctl/cluster/archive.hpp"

namespace armctl::cluster {

namespace {

class OneProcess final : public Cluster {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void Broadcast(std::string* /*bytes*/) const override {}
  std::vector<std::string> Gather(const std::string& bytes) const override { return {bytes}; }
};

// The first of `names` set to a positive integer (at most 10^7: no launcher starts more).
std::optional<int> PositiveFromEnvironment(std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const char* text = std::getenv(name);
    if (text == nullptr) continue;
    int value = 0;
    const char* end = text + std::strlen(text);
    const auto [ptr, ec] = std::from_chars(text, end, value);
    if (ec == std::errc() && ptr == end && value >= 1 && value <= 10'000'000) return value;
  }
  return std::nullopt;
}

}  // namespace

const Cluster& LocalCluster() {
  static const OneProcess local;
  return local;
}

std::vector<size_t> JobsOf(size_t count, int rank, int ranks) {
  std::vector<size_t> jobs;
  const auto step = static_cast<size_t>(std::max(ranks, 1));
  for (auto i = static_cast<size_t>(std::max(rank, 0)); i < count; i += step) jobs.push_back(i);
  return jobs;
}

std::vector<size_t> JobsOf(size_t count, const Cluster& cluster) {
  return JobsOf(count, cluster.rank(), cluster.size());
}

std::vector<std::string> AllGather(const Cluster& cluster, const std::string& bytes) {
  std::vector<std::string> parts = cluster.Gather(bytes);
  // Rank 0 sends the parts back as one message: a count, then each part's size and bytes.
  std::string all;
  if (cluster.root()) {
    for (const std::string& part : parts) {
      const auto n = static_cast<std::uint64_t>(part.size());
      all.append(reinterpret_cast<const char*>(&n), sizeof n);
      all += part;
    }
  }
  cluster.Broadcast(&all);
  if (cluster.root()) return parts;
  parts.clear();
  for (size_t at = 0; at < all.size();) {
    std::uint64_t n = 0;
    if (all.size() - at < sizeof n) break;
    std::memcpy(&n, all.data() + at, sizeof n);
    at += sizeof n;
    if (n > all.size() - at) break;
    parts.push_back(all.substr(at, static_cast<size_t>(n)));
    at += static_cast<size_t>(n);
  }
  if (parts.size() != static_cast<size_t>(cluster.size())) {
    throw MessageError("cluster: a gathered message ends early");
  }
  return parts;
}

void Phase(const Cluster& cluster, const std::function<void()>& work) {
  if (cluster.size() == 1) {
    work();
    return;
  }
  // Each rank's outcome: "" when its share succeeded, else 'i' (bad input) or 'e' (internal)
  // and the failure's what().
  std::exception_ptr failure;
  std::string outcome;
  try {
    work();
  } catch (const std::invalid_argument& e) {
    failure = std::current_exception();
    outcome = std::string("i") + e.what();
  } catch (const std::exception& e) {
    failure = std::current_exception();
    outcome = std::string("e") + e.what();
  } catch (...) {
    failure = std::current_exception();
    outcome = "eunknown exception";
  }
  const std::vector<std::string> outcomes = AllGather(cluster, outcome);
  if (failure) std::rethrow_exception(failure);
  for (size_t rank = 0; rank < outcomes.size(); ++rank) {
    const std::string& o = outcomes[rank];
    if (!o.empty()) throw PeerFailed(static_cast<int>(rank), o[0] == 'i', o.substr(1));
  }
}

int LaunchedRanks() {
  if (const auto n = PositiveFromEnvironment({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})) return *n;
  // srun's step (SLURM_PROCID marks a task of one; a batch script alone has only SLURM_NTASKS,
  // which is the allocation's, not this process's job).
  if (std::getenv("SLURM_PROCID") != nullptr) {
    return PositiveFromEnvironment({"SLURM_STEP_NUM_TASKS"}).value_or(1);
  }
  return 1;
}

int LaunchedRank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "SLURM_PROCID"}) {
    const char* text = std::getenv(name);
    if (text == nullptr) continue;
    int value = 0;
    const char* end = text + std::strlen(text);
    const auto [ptr, ec] = std::from_chars(text, end, value);
    if (ec == std::errc() && ptr == end && value >= 0) return value;
  }
  return 0;
}

bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

int LaunchedRanksOnNode() {
  return PositiveFromEnvironment(
             {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "SLURM_NTASKS_PER_NODE"})
      .value_or(1);
}

unsigned ThreadsPerRank(unsigned requested) {
  if (requested > 0) return requested;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // The default never exceeds what a study may run (a machine of 512 hardware threads).
  return std::clamp(cores / static_cast<unsigned>(LaunchedRanksOnNode()), 1u, kMaxDefaultThreads);
}

}  // namespace armctl::cluster
