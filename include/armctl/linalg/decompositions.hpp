#pragma once

// Eigen's dense decompositions, for every file of armctl that uses one: include this header, not
// <Eigen/Eigenvalues>, <Eigen/LU>, <Eigen/QR>, <Eigen/SVD>, <Eigen/Cholesky> or <Eigen/Dense>
// (the build refuses those elsewhere: src/CMakeLists.txt).
//
// The decompositions armctl uses on dynamic-size real matrices (and the QR of complex ones) are
// compiled once, in src/linalg/decompositions.cpp: the explicit instantiation declarations below
// tell every other translation unit not to instantiate and compile them again. They were the
// costliest part of the build: EigenSolver<MatrixXd> alone took 2.5 s of a translation unit's
// front end and more of its optimiser, in each of some 40 units, and about as much again under
// clang-tidy (docs/development.md). The code that calls them is unchanged; only where their
// machine code is generated.
//
// A member template is instantiated per argument type: compute() is declared here for a
// MatrixXd argument, which is what the constructors and MatrixBase::eigenvalues() pass (an
// expression is evaluated into a MatrixXd first). Other argument types (an Eigen::Ref, a block)
// still compile their own copy, correctly, only not shared.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

// ARMCTL_LINALG_INSTANCES(extern) declares the shared instances, ARMCTL_LINALG_INSTANCES()
// defines them (once, in decompositions.cpp).
// NOLINTBEGIN(bugprone-macro-parentheses)
#define ARMCTL_LINALG_INSTANCES(EXTERN)                                     \
  EXTERN template class Eigen::EigenSolver<Eigen::MatrixXd>;                \
  EXTERN template Eigen::EigenSolver<Eigen::MatrixXd>&                      \
  Eigen::EigenSolver<Eigen::MatrixXd>::compute<Eigen::MatrixXd>(            \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool);                      \
  EXTERN template class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>;     \
  EXTERN template Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>&           \
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>::compute<Eigen::MatrixXd>( \
      const Eigen::EigenBase<Eigen::MatrixXd>&, int);                       \
  EXTERN template class Eigen::JacobiSVD<Eigen::MatrixXd>;                  \
  EXTERN template class Eigen::HouseholderQR<Eigen::MatrixXd>;              \
  EXTERN template class Eigen::HouseholderQR<Eigen::MatrixXcd>;             \
  EXTERN template class Eigen::PartialPivLU<Eigen::MatrixXd>;               \
  EXTERN template class Eigen::LLT<Eigen::MatrixXd>;                        \
  EXTERN template Eigen::LLT<Eigen::MatrixXd>&                              \
  Eigen::LLT<Eigen::MatrixXd>::compute<Eigen::MatrixXd>(const Eigen::EigenBase<Eigen::MatrixXd>&);
// NOLINTEND(bugprone-macro-parentheses)

ARMCTL_LINALG_INSTANCES(extern)
