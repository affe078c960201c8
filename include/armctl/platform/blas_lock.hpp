#pragma once

// The process's one lock around the BLAS. Debian's OpenBLAS build that LAPACKE, CSDP and DSDP
// link here (libopenblas0-serial) is single-threaded and claims its scratch buffers without a
// lock: two threads inside it at once may compute with each other's numbers (4 x 4 dgemm calls
// from two threads gave thousands of wrong products in 40 million; an LQR's Riccati solve
// then failed its own checks or, where Newton refinement absorbed it, hid it). Every call that
// reaches the BLAS holds this lock (control/ordered_qz.cpp, lmi/csdp_backend.cpp,
// lmi/dsdp_backend.cpp); the library's own Eigen arithmetic does not use the BLAS.

#include <mutex>

namespace armctl::platform {

/// The lock. Held for one LAPACK call or one SDP solve; not recursive.
std::mutex& BlasMutex();

}  // namespace armctl::platform
