#include "armctl/platform/shared_library.hpp"

#include <dlfcn.h>

#include <utility>

namespace armctl::platform {

namespace {

std::string LoaderError() {
  const char* error = dlerror();
  return error != nullptr ? std::string(error) : std::string("unknown loader error");
}

}  // namespace

SharedLibrary::SharedLibrary(std::string soname, SymbolScope scope) : soname_(std::move(soname)) {
  handle_ = dlopen(soname_.c_str(),
                   RTLD_LAZY | (scope == SymbolScope::kGlobal ? RTLD_GLOBAL : RTLD_LOCAL));
  if (handle_ == nullptr) {
    throw LibraryUnavailable("cannot load " + soname_ + ": " + LoaderError());
  }
}

void* SharedLibrary::Address(const char* symbol) const {
  dlerror();  // clears a stale error, so that a null address can be told from a missing symbol
  void* address = dlsym(handle_, symbol);
  if (address == nullptr) {
    throw LibraryUnavailable(soname_ + " has no symbol " + symbol + ": " + LoaderError());
  }
  return address;
}

void RequireGlobalDefinition(const char* name, void* address) {
  if (dlsym(RTLD_DEFAULT, name) == address) return;
  Dl_info info;
  if (dladdr(address, &info) != 0 && info.dli_fname != nullptr) {
    // Already loaded: RTLD_NOLOAD only changes its scope to global.
    dlopen(info.dli_fname, RTLD_LAZY | RTLD_NOLOAD | RTLD_GLOBAL);
  }
  if (dlsym(RTLD_DEFAULT, name) != address) {
    throw LibraryUnavailable(std::string("the process does not export armctl's ") + name +
                             " (link with -Wl,--export-dynamic-symbol=" + name + ")");
  }
}

}  // namespace armctl::platform
