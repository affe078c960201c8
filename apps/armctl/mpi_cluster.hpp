#pragma once

// The MPI job a launcher (mpirun, mpiexec, srun) started this process in, as the studies'
// cluster::Cluster. Open MPI's libmpi is opened at run time, only when a launcher started the
// process, so that no other command pays for loading it (BENCHMARKS.md: start-up).

#include <memory>

#include "armctl/cluster/cluster.hpp"

namespace armctl::cli {

class MpiJob : public cluster::Cluster {
 public:
  /// Ends this rank's part of the job (MPI_Finalize).
  ~MpiJob() override = default;
  /// Ends the whole job at once, every rank, with `exit_code` (MPI_Abort): for a failure of
  /// one rank that the others cannot see, so that none of them waits for it.
  [[noreturn]] virtual void Abort(int exit_code) const = 0;
};

/// The job this process is a rank of, joined (MPI_Init_thread), when a launcher started it
/// (cluster::LaunchedByMpi); nullptr otherwise: the process then runs alone, as without MPI.
/// @throws std::invalid_argument when a launcher started several processes but this armctl was
///         built without MPI (ARMCTL_MPI=OFF), when the processes are not one job (srun without
///         an MPI plugin), or when libmpi cannot be opened.
std::unique_ptr<MpiJob> JoinMpiJob();

}  // namespace armctl::cli
