// Benchmarks of the LMI layer on the thesis-sized PDC problem: 32 rules, X (10 scalars) and
// W_1..W_32 (8 each): 266 scalars; (4.26) for each rule and (4.27) for each pair: 528 blocks of
// 4x4; X > 0 and four state-bound blocks of 5x5. The vertex systems come from the premise
// bounds recomputed in docs/thesis-notes.md (d = 5, |q2| <= 0.5, |qdot| <= 3.5).
#include <benchmark/benchmark.h>

#include <array>

#include "armctl/lmi/problem.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace {

using namespace armctl;
using Eigen::MatrixXd;

struct Vertex {
  MatrixXd A, B;
};

std::vector<Vertex> ThesisVertices() {
  const std::array<std::array<double, 2>, 4> a = {
      {{-2.515, -2.038}, {3.855, 4.182}, {2.129, 5.708}, {-56.665, -55.684}}};
  const std::array<double, 2> c2 = {0.88, 1.0};
  std::vector<Vertex> v;
  for (int mask = 0; mask < 32; ++mask) {
    Vertex x;
    x.A = MatrixXd::Zero(4, 4);
    x.A.block(0, 2, 2, 2).setIdentity();
    x.A(2, 2) = a[0][(mask >> 0) & 1];
    x.A(2, 3) = a[1][(mask >> 1) & 1];
    x.A(3, 2) = a[2][(mask >> 2) & 1];
    x.A(3, 3) = a[3][(mask >> 3) & 1];
    x.B = MatrixXd::Zero(4, 2);
    const double q2 = std::acos(c2[(mask >> 4) & 1]);
    x.B.bottomRows(2) = model::MassMatrixInverse(model::ArmParameters{}, Eigen::Vector2d(0, q2));
    v.push_back(x);
  }
  return v;
}

lmi::LmiProblem PdcProblem(const std::vector<Vertex>& v, double alpha) {
  lmi::LmiProblem p;
  const auto X = p.NewSymmetric(4, "X");
  std::vector<lmi::MatrixVariable> W;
  for (size_t i = 0; i < v.size(); ++i) W.push_back(p.NewMatrix(2, 4, "W"));
  const lmi::AffineExpr Xe(X);
  p.Add(X > 0, "X > 0");
  const std::array<double, 4> bound = {0.5, 0.5, 3.5, 3.5};
  for (int k = 0; k < 4; ++k) {
    const MatrixXd e = MatrixXd::Identity(4, 4).row(k);
    p.Add(lmi::Block({{Xe, Xe * e.transpose()},
                      {e * Xe, lmi::Constant(MatrixXd::Constant(1, 1, bound[k] * bound[k]))}}) >= 0,
          "state bound");
  }
  for (size_t i = 0; i < v.size(); ++i) {
    for (size_t j = 0; j <= i; ++j) {
      const lmi::AffineExpr BiWj = v[i].B * lmi::AffineExpr(W[j]);
      if (i == j) {
        p.Add(Xe * v[i].A.transpose() + v[i].A * Xe - BiWj - Transpose(BiWj) + 2 * alpha * Xe < 0);
      } else {
        const lmi::AffineExpr BjWi = v[j].B * lmi::AffineExpr(W[i]);
        p.Add(Xe * (v[i].A + v[j].A).transpose() + (v[i].A + v[j].A) * Xe - BiWj - Transpose(BiWj) -
                  BjWi - Transpose(BjWi) + 4 * alpha * Xe <=
              0);
      }
    }
  }
  return p;
}

void BM_LmiPdcAssembly(benchmark::State& state) {
  const auto v = ThesisVertices();
  for (auto _ : state) {
    auto p = PdcProblem(v, 0.5);
    benchmark::DoNotOptimize(p.constraints().data());
  }
}
BENCHMARK(BM_LmiPdcAssembly)->Unit(benchmark::kMillisecond);

void BM_LmiPdcSolve(benchmark::State& state) {
  const auto v = ThesisVertices();
  const auto p = PdcProblem(v, 0.5);
  lmi::LmiOptions o;
  o.backend = state.range(0) == 0 ? lmi::SdpBackend::kCsdp : lmi::SdpBackend::kDsdp;
  o.shift_nonstrict = state.range(1) != 0;
  lmi::LmiResult r;
  for (auto _ : state) {
    r = lmi::Solve(p, o);
    benchmark::DoNotOptimize(r.values.data());
  }
  state.SetLabel(std::string(lmi::ToString(o.backend)) + (o.shift_nonstrict ? " shift-all " : " ") +
                 lmi::ToString(r.status) + (r.certified ? " certified" : ""));
  state.counters["iterations"] = r.iterations;
  state.counters["solve_ms"] = 1e3 * r.solve_seconds;
  state.counters["assembly_ms"] = 1e3 * r.assembly_seconds;
}
BENCHMARK(BM_LmiPdcSolve)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Unit(benchmark::kMillisecond);

}  // namespace
