// The C of the TS-fuzzy kinds: the TS model's tables and rule weights (ts_pdc/weights.c), the
// PDC u = G(q) - sum h_i F_i x (ts_pdc/feedback.c) and the fuzzy observer in its discrete form
// (ts_pdc/observer.c), with their LMI certificates in the header.

#include "strategies/codegen.hpp"

#include <fmt/format.h>

#include "armctl/linear/discretization.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::codegen::kinds {

namespace {

// The tables and the weight function NAME_<tag>_weights of a TS model, `tag` "ctrl" or "obs".
std::string TsModelCode(const UnitText& unit, const fuzzy::TsModel& m, const std::string& tag) {
  const model::InertiaConstants k = model::Inertia(m.parameters());
  const int np = m.premises();
  Eigen::VectorXd lo(np), span(np);
  for (int j = 0; j < np; ++j) {
    lo(j) = m.premise_bounds()[static_cast<size_t>(j)].lo;
    span(j) = m.premise_bounds()[static_cast<size_t>(j)].hi - lo(j);
  }
  std::string s = fmt::format("/* The {} TS model ({}, {} premises, {} rules). */\n",
                              tag == "ctrl" ? "controller's" : "observer's",
                              fuzzy::ToString(m.kind()), np, m.rules());
  s += unit.Table(tag + "_inertia", "[3]", Eigen::Vector3d(k.a, k.b, k.d));  // a, b, d of M(q2)
  if (m.kind() != fuzzy::TsModelKind::kExact) {  // the exact model's premises do not use it
    s += unit.Table(tag + "_damping", "[2]", Eigen::Vector2d(m.parameters().d1, m.parameters().d2));
  }
  s += unit.Table(tag + "_gravity", "[2]", model::GravityCoefficients(m.parameters()));
  s += unit.Table(tag + "_premise_lo", fmt::format("[{}]", np), lo);
  s += unit.Table(tag + "_premise_span", fmt::format("[{}]", np), span);
  // The premises z(x) as fuzzy::TsModel::Premises computes them, by model.
  internal::TemplateData data;
  data.set("tag", tag);
  data.set("rules", std::to_string(m.rules()));
  data.set("premises", std::to_string(np));
  data.set("exact", m.kind() == fuzzy::TsModelKind::kExact);
  data.set("adjugate", m.kind() != fuzzy::TsModelKind::kExact);
  data.set("thesis", m.kind() == fuzzy::TsModelKind::kThesis);
  data.set("naive", m.kind() == fuzzy::TsModelKind::kNaive);
  return s + unit.Render("ts_pdc/weights.c", data);
}

// Per-rule matrices as one list, for UnitText::RuleTable.
template <typename Matrix>
std::vector<Eigen::MatrixXd> Dynamic(const std::vector<Matrix>& mats) {
  return {mats.begin(), mats.end()};
}

std::string CertificateText(const fuzzy::FuzzyDesign& d) {
  std::string s = fmt::format(
      "LMI certificate: feasible ({}), every LMI re-checked by its eigenvalues: max {:.3e} "
      "(< 0);\ndecay rate {:g}{}; max ||gain_i||_2 = {:.6g}{}; condition number {:.3g}{}.\n"
      "Lyapunov matrix P:\n",
      d.solver, d.lmi_max_eigenvalue, d.decay,
      d.sample_time ? fmt::format(" (discrete at {:g} s)", *d.sample_time) : "", d.max_gain_norm,
      d.gain_bound ? fmt::format(" (certified <= {:.6g})", *d.gain_bound) : "", d.cond_X,
      d.robust_vertices > 0 ? fmt::format("; robust over {} plant vertices", d.robust_vertices)
                            : "");
  return s + internal::MatrixText(d.P);
}

}  // namespace

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& /*d*/,
                     const study::FuzzyDesignOn& r) {
  const fuzzy::TsModel& m = *r.ts_model;
  FeedbackC c;
  c.gravity = true;
  c.tables = TsModelCode(unit, m, "ctrl") + unit.RuleTable("F", Dynamic(r.fuzzy.F));
  internal::TemplateData data;
  data.set("rules", std::to_string(m.rules()));
  c.functions = unit.Render("ts_pdc/feedback.c", data);
  // The TS model is of the arm about upright, held there by gravity compensation.
  c.operating_torque = model::GravityVector(m.parameters(), Eigen::Vector2d::Zero());
  const Eigen::Vector4d& box = m.box();
  c.provenance = fmt::format(
      "TS model: {} ({} rules) of the gravity-compensated arm over |q1| <= {:g}, |q2| <= {:g} "
      "rad,\n|dq1| <= {:g}, |dq2| <= {:g} rad/s: the law is the certified one inside this box "
      "only.\n",
      fuzzy::ToString(m.kind()), m.rules(), box(0), box(1), box(2), box(3));
  c.provenance += CertificateText(r.fuzzy);
  return c;
}

ObserverC ObserverOf(const UnitText& unit, const study::ObserverDesign& d,
                     const study::FuzzyDesignOn& r, double sample_time) {
  const fuzzy::TsModel& m = *r.ts_model;
  const bool direct = d.sample_time.has_value();
  // Each rule's discrete observer: the ZOH of (A_i, B_i) with K_i (direct), or the ZOH of
  // (A_i - K_i C, [B_i K_i]) (a continuous design).
  std::vector<Eigen::MatrixXd> A, B, K;
  Eigen::Matrix<double, 2, 4> C = Eigen::Matrix<double, 2, 4>::Zero();
  C.leftCols<2>().setIdentity();
  for (int i = 0; i < m.rules(); ++i) {
    const fuzzy::Vertex& v = m.vertices()[static_cast<size_t>(i)];
    const Eigen::Matrix<double, 4, 2>& Ki = r.fuzzy.K[static_cast<size_t>(i)];
    if (direct) {
      const linear::DiscreteModel z = linear::ZeroOrderHold(v.A, v.B, sample_time);
      A.emplace_back(z.Ad);
      B.emplace_back(z.Bd);
      K.emplace_back(Ki);
    } else {
      Eigen::Matrix4d inputs;
      inputs << v.B, Ki;
      const linear::DiscreteModel z = linear::ZeroOrderHold(v.A - Ki * C, inputs, sample_time);
      A.emplace_back(z.Ad);
      B.emplace_back(z.Bd.leftCols<2>());
      K.emplace_back(z.Bd.rightCols<2>());
    }
  }
  const bool from_plant = d.premises_from == fuzzy::PremiseSource::kPlant;
  ObserverC o;
  o.gravity = true;
  o.tables = TsModelCode(unit, m, "obs") + unit.RuleTable("obs_A", A) + unit.RuleTable("obs_B", B) +
             unit.RuleTable("obs_K", K);
  internal::TemplateData data;
  data.set("rules", std::to_string(m.rules()));
  data.set("from_plant", from_plant);
  data.set("direct", direct);
  o.functions = unit.Render("ts_pdc/observer.c", data);
  const std::string premises =
      from_plant
          ? "the premises from the previous reading's four numbers (premises_from = \"plant\":\n"
            "the velocities must be measured)"
          : "the premises from the previous estimate";
  o.form = direct
               ? "a direct discrete design, predictor form (fuzzy::DiscreteTsObserver):\n"
                 "xhat_k = sum h_i (Ad_i xhat_{k-1} + Bd_i (u_{k-1} - G(y_{k-1}))\n"
                 "+ K_i (y_{k-1} - C xhat_{k-1})), (Ad_i, Bd_i) the zero-order hold of each\n"
                 "rule, " +
                     premises + "."
               : "a continuous design, discretised at the sample time (fuzzy::ZohTsObserver): "
                 "the\nmemberships held over each period, each rule's observer with u and y held "
                 "solved\nexactly: xhat_k = sum h_i (Phi_i xhat_{k-1} + Gu_i (u_{k-1} - "
                 "G(y_{k-1})) + Gy_i y_{k-1}),\n[Phi_i, Gu_i, Gy_i] the zero-order hold of "
                 "(A_i - K_i C, [B_i K_i]); " +
                     premises +
                     ".\nExact for one rule; otherwise within O(T^2) per period of the "
                     "continuous observer.";
  o.provenance = CertificateText(r.fuzzy);
  return o;
}

}  // namespace armctl::codegen::kinds
