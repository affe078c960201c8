#pragma once

// Libraries that only some commands need (MuJoCo, the SDP solvers, LAPACK with OpenBLAS),
// opened on first use instead of by the dynamic loader at start-up. Loading them eagerly cost
// every process about 15 ms, most of it OpenBLAS's relocations, even `armctl linearize`, which
// uses none of them (BENCHMARKS.md: start-up).

#include <stdexcept>
#include <string>

namespace armctl::platform {

// A library or one of its symbols could not be loaded: the message names the library, the
// symbol where there is one, and the loader's reason.
class LibraryUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How a library's symbols are seen. kGlobal: they join the global scope (RTLD_GLOBAL), for a
// library whose own plugins look them up there (Open MPI's components resolve libmpi's so).
enum class SymbolScope { kLocal, kGlobal };

// One shared library, opened by its soname (RTLD_LAZY, and RTLD_LOCAL unless asked: its
// functions bind on first call, as for a linked library, and its symbols stay out of the global
// namespace; RTLD_NOW made `armctl design` 4 ms slower by binding all of LAPACK at once). It is
// never closed: the addresses it hands out stay valid for the whole process. Thread-safe
// (dlopen and dlsym are).
class SharedLibrary {
 public:
  // Throws LibraryUnavailable when the library cannot be opened.
  explicit SharedLibrary(std::string soname, SymbolScope scope = SymbolScope::kLocal);

  // The address of a function or object of the library; throws LibraryUnavailable when the
  // library does not define it.
  void* Address(const char* symbol) const;

  // Address() as a pointer of the symbol's declared type: Get<decltype(mj_step)>("mj_step").
  template <class Symbol>
  Symbol* Get(const char* symbol) const {
    return reinterpret_cast<Symbol*>(Address(symbol));
  }

  const std::string& soname() const { return soname_; }

 private:
  std::string soname_;
  void* handle_ = nullptr;
};

/// Puts `name`, defined at `address` by this process (the executable or a library armctl is
/// linked into), first in the process's global symbol scope, where a library opened later
/// looks up the hooks it lets applications replace (CSDP's user_exit). An executable must
/// export the symbol (the armctl_lmi target adds the link option); a shared object is promoted
/// to the global scope. Throws LibraryUnavailable when `name` would still resolve elsewhere.
void RequireGlobalDefinition(const char* name, void* address);

}  // namespace armctl::platform

// The symbol `name` of `library` with the type its header declares, named once.
#define ARMCTL_LIBRARY_SYMBOL(library, name) (library).Get<decltype(name)>(#name)
