#include "mpi_cluster.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef ARMCTL_WITH_MPI
// The C API only: Open MPI's C++ bindings would reference libmpi's objects at link time.
#define OMPI_SKIP_MPICXX 1
#include <mpi.h>

#include "armctl/platform/shared_library.hpp"
#ifndef OPEN_MPI
#error "armctl's MPI path opens Open MPI's libmpi at run time (its predefined handles by name)"
#endif
#endif

namespace armctl::cli {

#ifdef ARMCTL_WITH_MPI

namespace {

// The parts of libmpi the studies use, opened once. Open MPI's predefined handles
// (MPI_COMM_WORLD, MPI_BYTE, ...) are the addresses of its global objects, taken by name.
struct MpiLibrary {
  platform::SharedLibrary lib{ARMCTL_MPI_SONAME, platform::SymbolScope::kGlobal};
  decltype(MPI_Init_thread)* init_thread = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Init_thread);
  decltype(MPI_Finalize)* finalize = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Finalize);
  decltype(MPI_Abort)* abort = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Abort);
  decltype(MPI_Comm_rank)* comm_rank = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Comm_rank);
  decltype(MPI_Comm_size)* comm_size = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Comm_size);
  decltype(MPI_Bcast)* bcast = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Bcast);
  decltype(MPI_Send)* send = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Send);
  decltype(MPI_Recv)* recv = ARMCTL_LIBRARY_SYMBOL(lib, MPI_Recv);
  MPI_Comm world = static_cast<MPI_Comm>(lib.Address("ompi_mpi_comm_world"));
  MPI_Datatype byte = static_cast<MPI_Datatype>(lib.Address("ompi_mpi_byte"));
  MPI_Datatype uint64 = static_cast<MPI_Datatype>(lib.Address("ompi_mpi_uint64_t"));
};

// Messages travel in chunks MPI's int counts can hold.
constexpr size_t kChunk = size_t{1} << 30;
constexpr int kTag = 7;

class OpenMpiJob final : public MpiJob {
 public:
  OpenMpiJob() {
    // Funneled: worker threads simulate, only the main thread calls MPI.
    int provided = 0;
    if (mpi_.init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
      throw std::runtime_error("MPI_Init_thread failed");
    }
    mpi_.comm_rank(mpi_.world, &rank_);
    mpi_.comm_size(mpi_.world, &size_);
  }
  ~OpenMpiJob() override { mpi_.finalize(); }
  OpenMpiJob(const OpenMpiJob&) = delete;
  OpenMpiJob& operator=(const OpenMpiJob&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void Broadcast(std::string* bytes) const override {
    std::uint64_t n = root() ? bytes->size() : 0;
    Check(mpi_.bcast(&n, 1, mpi_.uint64, 0, mpi_.world));
    if (!root()) bytes->resize(static_cast<size_t>(n));
    for (size_t at = 0; at < bytes->size(); at += kChunk) {
      const auto len = static_cast<int>(std::min(kChunk, bytes->size() - at));
      Check(mpi_.bcast(bytes->data() + at, len, mpi_.byte, 0, mpi_.world));
    }
  }

  std::vector<std::string> Gather(const std::string& bytes) const override {
    if (!root()) {
      std::uint64_t n = bytes.size();
      Check(mpi_.send(&n, 1, mpi_.uint64, 0, kTag, mpi_.world));
      for (size_t at = 0; at < bytes.size(); at += kChunk) {
        const auto len = static_cast<int>(std::min(kChunk, bytes.size() - at));
        // MPI_Send takes a non-const buffer in older signatures; it only reads it.
        Check(mpi_.send(const_cast<char*>(bytes.data()) + at, len, mpi_.byte, 0, kTag, mpi_.world));
      }
      return {};
    }
    std::vector<std::string> parts(static_cast<size_t>(size_));
    parts[0] = bytes;
    for (int from = 1; from < size_; ++from) {
      std::uint64_t n = 0;
      Check(mpi_.recv(&n, 1, mpi_.uint64, from, kTag, mpi_.world, MPI_STATUS_IGNORE));
      std::string& part = parts[static_cast<size_t>(from)];
      part.resize(static_cast<size_t>(n));
      for (size_t at = 0; at < part.size(); at += kChunk) {
        const auto len = static_cast<int>(std::min(kChunk, part.size() - at));
        Check(
            mpi_.recv(part.data() + at, len, mpi_.byte, from, kTag, mpi_.world, MPI_STATUS_IGNORE));
      }
    }
    return parts;
  }

  [[noreturn]] void Abort(int exit_code) const override {
    mpi_.abort(mpi_.world, exit_code);
    std::_Exit(exit_code);  // MPI_Abort does not return; should it, end this rank anyway
  }

 private:
  // MPI's default error handler ends the job on any failure; a code that still comes back is
  // an internal error.
  static void Check(int code) {
    if (code != MPI_SUCCESS) throw std::runtime_error(fmt::format("MPI call failed ({})", code));
  }

  MpiLibrary mpi_;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace

std::unique_ptr<MpiJob> JoinMpiJob() {
  if (!cluster::LaunchedByMpi()) {
    if (cluster::LaunchedRanks() > 1) {
      throw std::invalid_argument(fmt::format(
          "srun started {} processes that are not one MPI job (srun --mpi=pmix, or mpirun)",
          cluster::LaunchedRanks()));
    }
    return nullptr;
  }
  std::unique_ptr<OpenMpiJob> job;
  try {
    job = std::make_unique<OpenMpiJob>();
  } catch (const platform::LibraryUnavailable& e) {
    throw std::invalid_argument(fmt::format("MPI: {}", e.what()));
  }
  return job;
}

#else

std::unique_ptr<MpiJob> JoinMpiJob() {
  if (cluster::LaunchedRanks() > 1) {
    throw std::invalid_argument(
        fmt::format("a launcher started {} processes, but this armctl was built without MPI "
                    "(ARMCTL_MPI=OFF): run it as one process, or rebuild with Open MPI installed",
                    cluster::LaunchedRanks()));
  }
  return nullptr;
}

#endif

}  // namespace armctl::cli
