#pragma once

// The processes a study is split over. A study (robustness, regions of attraction, the sweep)
// given a Cluster computes only the jobs of its rank and sends what it found to rank 0, which
// merges and owns the result; every job is a pure function of its index (and the seed), so
// the merged result is bit-identical to the one-process run for any number of ranks.
//
// The library knows only this interface and the one-process LocalCluster(); the MPI
// implementation lives in the program that is launched by mpirun or srun (apps/armctl), so
// that the library and its installed package do not depend on MPI.

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace armctl::cluster {

class Cluster {
 public:
  virtual ~Cluster() = default;

  /// This process's rank in [0, size()); rank 0 merges and writes the outputs.
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }

  /// Every rank gets rank 0's `bytes` (in place). Collective: every rank calls it.
  virtual void Broadcast(std::string* bytes) const = 0;
  /// Rank 0 gets every rank's bytes, in rank order (its own first); the others an empty
  /// vector. Collective.
  virtual std::vector<std::string> Gather(const std::string& bytes) const = 0;
};

/// The one-process cluster: rank 0 of 1, collectives that return their input.
const Cluster& LocalCluster();

/// The jobs of `rank` among `count` jobs split over `ranks`: every ranks-th index from `rank`
/// (cyclic, so that neighbouring jobs of similar cost, such as one strategy's samples, are
/// spread over the ranks), ascending.
std::vector<size_t> JobsOf(size_t count, int rank, int ranks);
/// JobsOf(count, cluster.rank(), cluster.size()).
std::vector<size_t> JobsOf(size_t count, const Cluster& cluster);

/// Every rank's bytes on every rank, in rank order (Gather, then Broadcast). Collective.
std::vector<std::string> AllGather(const Cluster& cluster, const std::string& bytes);

/// What a rank other than 0 throws when rank 0 failed before a collective (bad input, a
/// folder it may not write, ...): rank 0 reports the failure, the others end quietly with the
/// same exit code.
class RootFailed : public std::runtime_error {
 public:
  explicit RootFailed(int exit_code) : std::runtime_error("rank 0 failed"), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

/// What a rank throws when another rank's share of a Phase failed: the lowest failing rank,
/// its what(), and whether that was bad input (std::invalid_argument) or internal.
class PeerFailed : public std::runtime_error {
 public:
  PeerFailed(int rank, bool bad_input, const std::string& what)
      : std::runtime_error(what), rank_(rank), bad_input_(bad_input) {}
  int rank() const { return rank_; }
  bool bad_input() const { return bad_input_; }

 private:
  int rank_;
  bool bad_input_;
};

/// Runs this rank's share of one phase of a study, then lets every rank know whether any
/// rank's share failed: a rank whose share threw rethrows its failure, the others throw
/// PeerFailed naming the lowest failing rank. A failure on one rank so never leaves the others
/// waiting in the collective that ends the phase. Collective; on one process just work().
void Phase(const Cluster& cluster, const std::function<void()>& work);

/// How many processes the launcher that started this one (mpirun, srun, mpiexec) started, from
/// the variables it sets (OMPI_COMM_WORLD_SIZE, PMI_SIZE, SLURM_STEP_NUM_TASKS of an srun
/// task); 1 when it was not launched by one.
int LaunchedRanks();

/// This process's rank among LaunchedRanks() (OMPI_COMM_WORLD_RANK, PMI_RANK, PMIX_RANK,
/// SLURM_PROCID); 0 when it was not launched by one.
int LaunchedRank();

/// True when an MPI launcher started this process (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK
/// is set): it is then one rank of an MPI job and must join it.
bool LaunchedByMpi();

/// The processes of this rank's node that the launcher started (OMPI_COMM_WORLD_LOCAL_SIZE,
/// SLURM_NTASKS_PER_NODE...); 1 when unknown. The default thread count per rank is the node's
/// cores divided by this, so that ranks on one node do not oversubscribe it.
int LaunchedRanksOnNode();

/// The most threads the default gives a rank: study::kMaxThreads, the bound of every study.
inline constexpr unsigned kMaxDefaultThreads = 256;

/// The worker threads of a rank when the user gave `requested` (0: the default above, at most
/// kMaxDefaultThreads).
unsigned ThreadsPerRank(unsigned requested);

}  // namespace armctl::cluster
