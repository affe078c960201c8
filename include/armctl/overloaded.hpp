#pragma once

// Overloaded{[](const A&) {...}, [](const B&) {...}}: one callable of several lambdas, for an
// exhaustive std::visit over a variant of kinds (a kind without its lambda does not compile).
// Outside the modules, like demand.hpp, so that every layer may use it.

namespace armctl {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
// Spelled out for the compilers without C++20's aggregate deduction (clang before 17).
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace armctl
