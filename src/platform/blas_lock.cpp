#include "armctl/platform/blas_lock.hpp"

namespace armctl::platform {

std::mutex& BlasMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace armctl::platform
