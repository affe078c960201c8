// The C text of an exported unit (c_export.hpp): the numbers of the designs as const tables,
// and the per-sample computation written to follow the library's own blocks operation by
// operation (sim::StateFeedbackController, fuzzy::PdcController, fuzzy::TsModel::Weights,
// the discrete observers of study::DigitalObserver), so that both round alike.

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "armctl/codegen/c_export.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/overloaded.hpp"

namespace armctl::codegen {

namespace {

using study::AffineLaw;
using study::ControllerDesign;
using study::FuzzyDesignOn;
using study::LuenbergerLaw;
using study::ObserverDesign;
using study::PdcLaw;
using study::PdGravityLaw;
using study::TsObserverLaw;

// ---- text helpers ------------------------------------------------------------------------

std::string ReplaceAll(std::string text, std::string_view from, std::string_view to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
  }
  return text;
}

// Replaces every "@N@" of a template by the unit's name (the one placeholder of the templates,
// which hold no user text).
std::string Expand(const std::string& text, const std::string& name) {
  return ReplaceAll(text, "@N@", name);
}

// Text that goes into a C comment: printable ASCII only, and nothing that ends the comment
// ("*/"), opens one ("/*", a warning) or forms a trigraph ("??").
std::string CommentSafe(std::string_view text) {
  std::string out;
  for (char c : text) {
    const bool printable = c == '\n' || (c >= ' ' && c <= '~');
    const char kept = printable ? c : '_';
    const char last = out.empty() ? '\0' : out.back();
    if ((kept == '/' && last == '*') || (kept == '*' && last == '/') ||
        (kept == '?' && last == '?')) {
      out += ' ';
    }
    out += kept;
  }
  return out;
}

// Every line prefixed by " * " (a block comment's body).
std::string CommentLines(std::string_view text) {
  std::string out;
  std::istringstream lines{std::string(CommentSafe(text))};
  for (std::string line; std::getline(lines, line);) {
    out += line.empty() ? " *\n" : " * " + line + "\n";
  }
  return out;
}

// A double as a C literal that reads back to the same double.
std::string Literal(double v) {
  if (v == 0.0) return "0.0";  // and not "-0.0"
  std::string s = fmt::format("{:.17g}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// A C initializer of a matrix ({...} rows of {...}), or of a vector when it has one column.
std::string Initializer(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& indent) {
  const auto row = [&](Eigen::Index r) {
    std::string s = "{";
    for (Eigen::Index c = 0; c < M.cols(); ++c) s += (c ? ", " : "") + Literal(M(r, c));
    return s + "}";
  };
  if (M.cols() == 1) {
    std::string s = "{";
    for (Eigen::Index r = 0; r < M.rows(); ++r) s += (r ? ", " : "") + Literal(M(r, 0));
    return s + "}";
  }
  std::string s = "{";
  for (Eigen::Index r = 0; r < M.rows(); ++r) s += (r ? ",\n" + indent + " " : "") + row(r);
  return s + "}";
}

std::string Table(const std::string& name, const std::string& dims,
                  const Eigen::Ref<const Eigen::MatrixXd>& M) {
  return fmt::format("static const @N@_real @N@_{}{} = {};\n", name, dims, Initializer(M, "  "));
}

// One table of per-rule matrices: name[R][rows][cols].
template <typename Matrix>
std::string RuleTable(const std::string& name, const std::vector<Matrix>& mats) {
  std::string s = fmt::format("static const @N@_real @N@_{}[{}][{}][{}] = {{\n", name, mats.size(),
                              Matrix::RowsAtCompileTime, Matrix::ColsAtCompileTime);
  for (size_t i = 0; i < mats.size(); ++i) {
    s += "  " + Initializer(mats[i], "   ") + (i + 1 < mats.size() ? ",\n" : "\n");
  }
  return s + "};\n";
}

std::string MatrixText(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  std::string s;
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += "  [";
    for (Eigen::Index c = 0; c < M.cols(); ++c)
      s += fmt::format("{}{:>13.6g}", c ? " " : "", M(r, c));
    s += "]\n";
  }
  return s;
}

// The table of `name` ([[controller]] or [[observer]]) in the resolved scenario's TOML.
std::string SpecToml(const std::string& toml, const std::string& header, const std::string& name) {
  const std::string start = header + "\nname = \"" + name + "\"\n";
  const size_t at = toml.find(start);
  if (at == std::string::npos) return {};
  const size_t end = toml.find("\n\n", at);
  return toml.substr(at, end == std::string::npos ? std::string::npos : end - at + 1);
}

// A table ("[plant]") of the resolved scenario's TOML, up to the blank line that ends it.
std::string TableToml(const std::string& toml, const std::string& header) {
  const size_t at = toml.find(header + "\n");
  if (at == std::string::npos) return {};
  const size_t end = toml.find("\n\n", at);
  return toml.substr(at, end == std::string::npos ? std::string::npos : end - at + 1);
}

// ---- the TS model as C -----------------------------------------------------------------------

// Tables and weight function of a TS model, prefixed `tag` ("ctrl" or "obs").
std::string TsModelCode(const fuzzy::TsModel& m, const std::string& tag) {
  const model::InertiaConstants k = model::Inertia(m.parameters());
  const Eigen::Vector2d g = model::GravityCoefficients(m.parameters());
  const int np = m.premises();
  Eigen::VectorXd lo(np), span(np);
  for (int j = 0; j < np; ++j) {
    lo(j) = m.premise_bounds()[static_cast<size_t>(j)].lo;
    span(j) = m.premise_bounds()[static_cast<size_t>(j)].hi - lo(j);
  }
  std::string s = fmt::format("/* The {} TS model ({}, {} premises, {} rules). */\n",
                              tag == "ctrl" ? "controller's" : "observer's",
                              fuzzy::ToString(m.kind()), np, m.rules());
  s += Table(tag + "_inertia", "[3]", Eigen::Vector3d(k.a, k.b, k.d));  // a, b, d of M(q2)
  if (m.kind() != fuzzy::TsModelKind::kExact) {  // the exact model's premises do not use it
    s += Table(tag + "_damping", "[2]", Eigen::Vector2d(m.parameters().d1, m.parameters().d2));
  }
  s += Table(tag + "_gravity", "[2]", g);
  s += Table(tag + "_premise_lo", fmt::format("[{}]", np), lo);
  s += Table(tag + "_premise_span", fmt::format("[{}]", np), span);
  // The premises z(x) (fuzzy::TsModel::Premises), then the memberships and their products.
  std::string premises;
  switch (m.kind()) {
    case fuzzy::TsModelKind::kExact:
      premises = "  z[0] = w;\n  z[1] = c;\n  z[2] = x[2] * s;\n  z[3] = x[3] * s;\n";
      break;
    case fuzzy::TsModelKind::kThesis:
    case fuzzy::TsModelKind::kNaive:
      premises =
          "  {\n"
          "    /* -M^-1 (Cr + Dc) = (-w adj M) (Cr + Dc) */\n"
          "    const @N@_real p = x[2] * s, r = x[3] * s;\n"
          "    const @N@_real d11 = @N@_R(-2.0) * b * r + TAG_damping[0], d12 = -b * r;\n"
          "    const @N@_real d21 = b * p, d22 = TAG_damping[1];\n"
          "    const @N@_real a11 = -w * d, a12 = -w * -(d + b * c);\n"
          "    const @N@_real a22 = -w * (a + @N@_R(2.0) * b * c);\n"
          "    z[0] = a11 * d11 + a12 * d21;\n"
          "    z[1] = a11 * d12 + a12 * d22;\n"
          "    z[2] = a12 * d11 + a22 * d21;\n"
          "    z[3] = a12 * d12 + a22 * d22;\n";
      if (m.kind() == fuzzy::TsModelKind::kThesis) {
        premises += "    z[4] = c;\n  }\n";
      } else {
        premises +=
            "    z[4] = w * d;\n    z[5] = w * -(d + b * c);\n    z[6] = w * (a + @N@_R(2.0) * b * "
            "c);\n  }\n";
      }
      break;
  }
  std::string weights =
      "/* Normalised rule weights h[i] >= 0 (sum 1) at the state x; memberships clamped to [0, 1]\n"
      " * outside the model's box (fuzzy::TsModel::Weights). */\n"
      "static void TAG_weights(const @N@_real x[4], @N@_real h[TAG_RULES]) {\n"
      "  const @N@_real a = TAG_inertia[0], b = TAG_inertia[1], d = TAG_inertia[2];\n"
      "  const @N@_real s = @N@_SIN(x[1]), c = @N@_COS(x[1]);\n"
      "  const @N@_real w = @N@_R(1.0) / (d * (a - d) - b * b * c * c); /* 1 / det M */\n"
      "  @N@_real z[TAG_PREMISES];\n"
      "  int j, count = 1;\n"
      "  long i;\n" +
      premises +
      "  h[0] = @N@_R(1.0);\n"
      "  for (j = 0; j < TAG_PREMISES; ++j) {\n"
      "    @N@_real m2 = @N@_R(0.5), m1;\n"
      "    if (TAG_premise_span[j] > @N@_R(0.0)) {\n"
      "      m2 = (z[j] - TAG_premise_lo[j]) / TAG_premise_span[j];\n"
      "      m2 = m2 < @N@_R(0.0) ? @N@_R(0.0) : (m2 > @N@_R(1.0) ? @N@_R(1.0) : m2);\n"
      "    }\n"
      "    m1 = @N@_R(1.0) - m2;\n"
      "    for (i = count - 1; i >= 0; --i) {\n"
      "      h[2 * i + 1] = h[i] * m2;\n"
      "      h[2 * i] = h[i] * m1;\n"
      "    }\n"
      "    count *= 2;\n"
      "  }\n"
      "}\n";
  // TAG_: the model's sizes, and the prefix of its tables and function.
  weights = ReplaceAll(weights, "TAG_RULES", std::to_string(m.rules()));
  weights = ReplaceAll(weights, "TAG_PREMISES", std::to_string(np));
  weights = ReplaceAll(weights, "TAG_", "@N@_" + tag + "_");
  return s + weights;
}

// G(q) with the gravity coefficients of a table (model::GravityVector).
const char* const kGravityFunction =
    "/* Gravity torque G(q), N m (g = {g1, g2}: G = -[g1 sin q1 + g2 sin(q1 + q2); g2 sin(q1 + "
    "q2)]). */\n"
    "static void @N@_gravity_torque(const @N@_real g[2], const @N@_real q1, const @N@_real q2,\n"
    "                               @N@_real out[2]) {\n"
    "  const @N@_real s12 = @N@_SIN(q1 + q2);\n"
    "  out[0] = -g[0] * @N@_SIN(q1) - g[1] * s12;\n"
    "  out[1] = -g[1] * s12;\n"
    "}\n";

// ---- the feedback ----------------------------------------------------------------------------

struct Code {
  std::string tables;
  std::string functions;
  bool gravity = false;  ///< uses @N@_gravity_torque
};

// u = u0 - K (x - x0).
Code AffineCode(const AffineLaw& law) {
  Code code;
  code.tables =
      Table("K", "[2][4]", *law.K) + Table("x0", "[4]", law.x0) + Table("u0", "[2]", law.u0);
  code.functions =
      "/* Linear state feedback about the operating point: u = u0 - K (x - x0)\n"
      " * (sim::StateFeedbackController). */\n"
      "static void @N@_feedback(const @N@_real x[4], @N@_real u[2]) {\n"
      "  const @N@_real e0 = x[0] - @N@_x0[0], e1 = x[1] - @N@_x0[1];\n"
      "  const @N@_real e2 = x[2] - @N@_x0[2], e3 = x[3] - @N@_x0[3];\n"
      "  u[0] = @N@_u0[0] + -(@N@_K[0][0] * e0 + @N@_K[0][1] * e1 + @N@_K[0][2] * e2 + "
      "@N@_K[0][3] * e3);\n"
      "  u[1] = @N@_u0[1] + -(@N@_K[1][0] * e0 + @N@_K[1][1] * e1 + @N@_K[1][2] * e2 + "
      "@N@_K[1][3] * e3);\n"
      "}\n";
  return code;
}

// u = G(q) - Kp (q - q*) - Kd dq.
Code PdGravityCode(const PdGravityLaw& law) {
  const control::PdGravityResult& pd = law.design->pd;
  Code code;
  code.gravity = true;
  code.tables = Table("ctrl_gravity", "[2]", model::GravityCoefficients(law.design->arm)) +
                Table("kp", "[2]", pd.gains.kp) + Table("kd", "[2]", pd.gains.kd) +
                Table("target", "[2]", pd.target);
  code.functions =
      "/* PD plus gravity compensation: u = G(q) - Kp (q - q*) - Kd dq\n"
      " * (sim::StateFeedbackController with gravity). */\n"
      "static void @N@_feedback(const @N@_real x[4], @N@_real u[2]) {\n"
      "  @N@_gravity_torque(@N@_ctrl_gravity, x[0], x[1], u);\n"
      "  u[0] -= @N@_kp[0] * (x[0] - @N@_target[0]) + @N@_kd[0] * x[2];\n"
      "  u[1] -= @N@_kp[1] * (x[1] - @N@_target[1]) + @N@_kd[1] * x[3];\n"
      "}\n";
  return code;
}

// u = G(q) - sum h_i F_i x.
Code PdcCode(const PdcLaw& law) {
  const FuzzyDesignOn* f = law.design;
  Code code;
  code.gravity = true;
  code.tables = TsModelCode(*f->ts_model, "ctrl") + RuleTable("F", f->fuzzy.F);
  code.functions =
      "/* The PDC: u = G(q) - sum h_i F_i x (fuzzy::PdcController). */\n"
      "static void @N@_feedback(const @N@_real x[4], @N@_real u[2]) {\n"
      "  @N@_real h[" +
      std::to_string(f->ts_model->rules()) +
      "];\n"
      "  int i;\n"
      "  @N@_ctrl_weights(x, h);\n"
      "  @N@_gravity_torque(@N@_ctrl_gravity, x[0], x[1], u);\n"
      "  for (i = 0; i < " +
      std::to_string(f->ts_model->rules()) +
      "; ++i) {\n"
      "    if (h[i] != @N@_R(0.0)) {\n"
      "      const @N@_real (*F)[4] = @N@_F[i];\n"
      "      const @N@_real f0 = F[0][0] * x[0] + F[0][1] * x[1] + F[0][2] * x[2] + F[0][3] * "
      "x[3];\n"
      "      const @N@_real f1 = F[1][0] * x[0] + F[1][1] * x[1] + F[1][2] * x[2] + F[1][3] * "
      "x[3];\n"
      "      u[0] -= h[i] * f0;\n"
      "      u[1] -= h[i] * f1;\n"
      "    }\n"
      "  }\n"
      "}\n";
  return code;
}

Code FeedbackCode(const ControllerDesign& c) {
  return std::visit(Overloaded{[](const AffineLaw& l) { return AffineCode(l); },
                               [](const PdGravityLaw& l) { return PdGravityCode(l); },
                               [](const PdcLaw& l) { return PdcCode(l); }},
                    c.law());
}

// ---- the observer ----------------------------------------------------------------------------

// The two matrix-vector products of the observers.
const char* const kMatVecFunctions =
    "/* out = M v for a 4 x 4 and a 4 x 2 matrix. */\n"
    "static void @N@_mul44(const @N@_real M[4][4], const @N@_real v[4], @N@_real out[4]) {\n"
    "  int r;\n"
    "  for (r = 0; r < 4; ++r) out[r] = M[r][0] * v[0] + M[r][1] * v[1] + M[r][2] * v[2] + "
    "M[r][3] * v[3];\n"
    "}\n"
    "static void @N@_mul42(const @N@_real M[4][2], const @N@_real v[2], @N@_real out[4]) {\n"
    "  int r;\n"
    "  for (r = 0; r < 4; ++r) out[r] = M[r][0] * v[0] + M[r][1] * v[1];\n"
    "}\n";

// The observer of a unit: tables, the start (first sample) and the update (every later one),
// and the one line of the header that names its discrete form.
struct ObserverCode {
  Code code;
  std::string form;
};

ObserverCode LuenbergerCode(const ObserverDesign& o, double T) {
  ObserverCode out;
  const linear::ArmLinearization& lin = o.linearization;
  const Eigen::Matrix<double, 4, 2> L = o.luenberger()->L;
  std::string& tables = out.code.tables;
  tables = Table("obs_x0", "[4]", lin.x0) + Table("obs_u0", "[2]", lin.u0);
  const bool direct = o.sample_time.has_value();
  const bool current = direct && o.form == linear::DiscreteObserverForm::kCurrent;
  // The prediction x0 + A (xhat - x0) + B (u - u0), then the correction of the form.
  std::string update =
      "  @N@_real e[4], du[2], a[4], b[4], c[4];\n"
      "  int r;\n"
      "  for (r = 0; r < 4; ++r) e[r] = s->xhat[r] - @N@_obs_x0[r];\n"
      "  du[0] = s->u_prev[0] - @N@_obs_u0[0];\n"
      "  du[1] = s->u_prev[1] - @N@_obs_u0[1];\n"
      "  @N@_mul44(@N@_obs_A, e, a);\n"
      "  @N@_mul42(@N@_obs_B, du, b);\n";
  if (!direct) {
    const Eigen::Matrix4d A_obs = lin.sys.A - L * lin.sys.C;
    Eigen::Matrix<double, 4, 4> inputs;
    inputs << lin.sys.B, L;
    const linear::DiscreteModel d = linear::ZeroOrderHold(A_obs, inputs, T);
    tables += Table("obs_A", "[4][4]", d.Ad) + Table("obs_B", "[4][2]", d.Bd.leftCols<2>()) +
              Table("obs_L", "[4][2]", d.Bd.rightCols<2>()) +
              Table("obs_y0", "[2]", lin.sys.C * lin.x0);
    update +=
        "  {\n"
        "    @N@_real dy[2];\n"
        "    dy[0] = s->y_prev[0] - @N@_obs_y0[0];\n"
        "    dy[1] = s->y_prev[1] - @N@_obs_y0[1];\n"
        "    @N@_mul42(@N@_obs_L, dy, c);\n"
        "  }\n"
        "  for (r = 0; r < 4; ++r) s->xhat[r] = @N@_obs_x0[r] + a[r] + b[r] + c[r];\n";
    out.form =
        "a continuous design, discretised at the sample time: its equation with u and y held\n"
        "over each period solved exactly (the zero-order hold of (A - L C, [B L]);\n"
        "sim::ZohLuenbergerObserver): xhat_k = x0 + Phi (xhat_{k-1} - x0)\n"
        "+ Gu (u_{k-1} - u0) + Gy (y_{k-1} - C x0). Exact when the torque applies for the\n"
        "whole period.";
    out.code.functions =
        "/* The estimate at the first sample, from the initial one. */\n"
        "static void @N@_observer_start(@N@_state* s, const @N@_real y[@N@_NY]) {\n"
        "  (void)s;\n  (void)y;\n}\n";
  } else {
    const linear::DiscreteModel d = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, T);
    tables += Table("obs_A", "[4][4]", d.Ad) + Table("obs_B", "[4][2]", d.Bd) +
              Table("obs_L", "[4][2]", L);
    // predicted = x0 + a + b; current: + L (y_k - predicted_q); predictor: + L (y_{k-1} - xhat_q).
    update += "  for (r = 0; r < 4; ++r) a[r] = @N@_obs_x0[r] + a[r] + b[r];\n";
    update += current ? "  {\n"
                        "    @N@_real innovation[2];\n"
                        "    innovation[0] = y[0] - a[0];\n"
                        "    innovation[1] = y[1] - a[1];\n"
                        "    @N@_mul42(@N@_obs_L, innovation, c);\n"
                        "  }\n"
                      : "  {\n"
                        "    @N@_real innovation[2];\n"
                        "    innovation[0] = s->y_prev[0] - s->xhat[0];\n"
                        "    innovation[1] = s->y_prev[1] - s->xhat[1];\n"
                        "    @N@_mul42(@N@_obs_L, innovation, c);\n"
                        "  }\n";
    update += "  for (r = 0; r < 4; ++r) s->xhat[r] = a[r] + c[r];\n";
    out.form = current
                   ? "a direct discrete design, current form (sim::DiscreteLuenbergerObserver):\n"
                     "xbar_k = x0 + Ad (xhat_{k-1} - x0) + Bd (u_{k-1} - u0),\n"
                     "xhat_k = xbar_k + L (y_k - C xbar_k); at the first sample\n"
                     "xhat_0 = xhat0 + L (y_0 - C xhat0)."
                   : "a direct discrete design, predictor form (sim::DiscreteLuenbergerObserver):\n"
                     "xhat_k = x0 + Ad (xhat_{k-1} - x0) + Bd (u_{k-1} - u0)\n"
                     "+ L (y_{k-1} - C xhat_{k-1}).";
    out.code.functions =
        current ? "/* The estimate at the first sample, from the initial one. */\n"
                  "static void @N@_observer_start(@N@_state* s, const @N@_real y[@N@_NY]) {\n"
                  "  @N@_real innovation[2], c[4];\n"
                  "  int r;\n"
                  "  innovation[0] = y[0] - s->xhat[0];\n"
                  "  innovation[1] = y[1] - s->xhat[1];\n"
                  "  @N@_mul42(@N@_obs_L, innovation, c);\n"
                  "  for (r = 0; r < 4; ++r) s->xhat[r] = s->xhat[r] + c[r];\n"
                  "}\n"
                : "/* The estimate at the first sample, from the initial one. */\n"
                  "static void @N@_observer_start(@N@_state* s, const @N@_real y[@N@_NY]) {\n"
                  "  (void)s;\n  (void)y;\n}\n";
  }
  out.code.functions =
      std::string(kMatVecFunctions) + out.code.functions +
      "/* The estimate at a later sample, from the previous one, u and y (header: its form). */\n"
      "static void @N@_observer_update(@N@_state* s, const @N@_real "
      "y[@N@_NY]) {\n" +
      update + (current ? "" : "  (void)y;\n") + "}\n";
  return out;
}

ObserverCode FuzzyObserverCode(const ObserverDesign& o, const FuzzyDesignOn& f, double T) {
  ObserverCode out;
  const fuzzy::TsModel& m = *f.ts_model;
  const bool direct = o.sample_time.has_value();
  std::vector<Eigen::Matrix4d> A;
  std::vector<Eigen::Matrix<double, 4, 2>> B, K;
  Eigen::Matrix<double, 2, 4> C = Eigen::Matrix<double, 2, 4>::Zero();
  C.leftCols<2>().setIdentity();
  for (int i = 0; i < m.rules(); ++i) {
    const fuzzy::Vertex& v = m.vertices()[static_cast<size_t>(i)];
    const Eigen::Matrix<double, 4, 2>& Ki = f.fuzzy.K[static_cast<size_t>(i)];
    if (direct) {
      const linear::DiscreteModel d = linear::ZeroOrderHold(v.A, v.B, T);
      A.emplace_back(d.Ad);
      B.emplace_back(d.Bd);
      K.push_back(Ki);
    } else {
      Eigen::Matrix4d inputs;
      inputs << v.B, Ki;
      const linear::DiscreteModel d = linear::ZeroOrderHold(v.A - Ki * C, inputs, T);
      A.emplace_back(d.Ad);
      B.emplace_back(d.Bd.leftCols<2>());
      K.emplace_back(d.Bd.rightCols<2>());
    }
  }
  out.code.tables =
      TsModelCode(m, "obs") + RuleTable("obs_A", A) + RuleTable("obs_B", B) + RuleTable("obs_K", K);
  const bool from_plant = o.premises_from == fuzzy::PremiseSource::kPlant;
  // The rule's third term: K_i (y - C xhat) for a direct design, Gy_i y for a discretised one.
  const std::string third = direct ? "    innovation[0] = s->y_prev[0] - s->xhat[0];\n"
                                     "    innovation[1] = s->y_prev[1] - s->xhat[1];\n"
                                   : "    innovation[0] = s->y_prev[0];\n"
                                     "    innovation[1] = s->y_prev[1];\n";
  out.code.functions =
      std::string(kMatVecFunctions) +
      "/* The estimate at the first sample, from the initial one. */\n"
      "static void @N@_observer_start(@N@_state* s, const @N@_real y[@N@_NY]) {\n"
      "  (void)s;\n  (void)y;\n}\n"
      "/* The estimate at a later sample, from the previous one, u and y (header: its form). */\n"
      "static void @N@_observer_update(@N@_state* s, const @N@_real y[@N@_NY]) {\n"
      "  @N@_real h[" +
      std::to_string(m.rules()) +
      "], g[2], um[2], innovation[2], next[4];\n"
      "  int i, r;\n"
      "  (void)y;\n"
      "  for (r = 0; r < 4; ++r) next[r] = @N@_R(0.0);\n" +
      (from_plant ? "  @N@_obs_weights(s->y_prev, h); /* premises of the previous reading */\n"
                  : "  @N@_obs_weights(s->xhat, h); /* premises of the previous estimate */\n") +
      "  @N@_gravity_torque(@N@_obs_gravity, s->y_prev[0], s->y_prev[1], g);\n"
      "  um[0] = s->u_prev[0] - g[0];\n"
      "  um[1] = s->u_prev[1] - g[1];\n" +
      "  {\n" + third +
      "  }\n"
      "  for (i = 0; i < " +
      std::to_string(m.rules()) +
      "; ++i) {\n"
      "    @N@_real a[4], b[4], c[4];\n"
      "    if (h[i] == @N@_R(0.0)) continue;\n"
      "    @N@_mul44(@N@_obs_A[i], s->xhat, a);\n"
      "    @N@_mul42(@N@_obs_B[i], um, b);\n"
      "    @N@_mul42(@N@_obs_K[i], innovation, c);\n"
      "    for (r = 0; r < 4; ++r) next[r] += h[i] * (a[r] + b[r] + c[r]);\n"
      "  }\n"
      "  for (r = 0; r < 4; ++r) s->xhat[r] = next[r];\n"
      "}\n";
  const std::string premises =
      from_plant
          ? "the premises from the previous reading's four numbers (premises_from = \"plant\":\n"
            "the velocities must be measured)"
          : "the premises from the previous estimate";
  out.form = direct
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
  return out;
}

ObserverCode ObserverCodeOf(const ObserverDesign& o, double T) {
  return std::visit(
      Overloaded{[&](const LuenbergerLaw&) { return LuenbergerCode(o, T); },
                 [&](const TsObserverLaw& l) { return FuzzyObserverCode(o, *l.design, T); }},
      o.law());
}

// ---- the provenance comment ------------------------------------------------------------------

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
  return s + MatrixText(d.P);
}

std::string ControllerText(const ControllerDesign& c, const std::string& toml) {
  std::string s =
      fmt::format("Controller '{}' ({}), as the scenario resolves it:\n", c.name, c.type());
  s += SpecToml(toml, "[[controller]]", c.name);
  const auto poles = [&](const char* what) {
    return fmt::format(
        "Closed-loop poles {} ({}): {}\n", what,
        c.sample_time ? "z-plane, direct discrete design" : "s-plane, continuous design",
        linear::FormatComplexList(*c.closed_loop_poles()));
  };
  return s +
         std::visit(
             Overloaded{
                 [&](const AffineLaw& l) {
                   std::string t =
                       fmt::format("Gain K (u = u0 - K (x - x0)):\n{}", MatrixText(*l.K));
                   t += fmt::format("Operating point x0 = [{}], u0 = [{}]\n",
                                    fmt::join(l.x0.data(), l.x0.data() + 4, ", "),
                                    fmt::join(l.u0.data(), l.u0.data() + 2, ", "));
                   return t + poles("of the design");
                 },
                 [&](const PdGravityLaw& l) {
                   const control::PdGravityResult& pd = l.design->pd;
                   std::string t = fmt::format(
                       "PD plus gravity compensation: u = G(q) - Kp (q - q*) - Kd dq, globally\n"
                       "asymptotically stable on the exact model (Takegaki-Arimoto).\n"
                       "Kp = diag({}, {}) N m/rad, Kd = diag({}, {}) N m s/rad, q* = [{}, {}] "
                       "rad\n",
                       pd.gains.kp(0), pd.gains.kp(1), pd.gains.kd(0), pd.gains.kd(1), pd.target(0),
                       pd.target(1));
                   return t + poles("of its linearisation at q*");
                 },
                 [&](const PdcLaw& l) {
                   const FuzzyDesignOn& f = *l.design;
                   const Eigen::Vector4d& box = f.ts_model->box();
                   std::string t = fmt::format(
                       "TS model: {} ({} rules) of the gravity-compensated arm over |q1| <= {:g}, "
                       "|q2| "
                       "<= {:g} rad,\n|dq1| <= {:g}, |dq2| <= {:g} rad/s: the law is the certified "
                       "one "
                       "inside this box only.\n",
                       fuzzy::ToString(f.ts_model->kind()), f.ts_model->rules(), box(0), box(1),
                       box(2), box(3));
                   return t + CertificateText(f.fuzzy);
                 }},
             c.law());
}

std::string ObserverText(const ObserverDesign& o, const std::string& toml,
                         const std::string& form) {
  std::string s =
      fmt::format("Observer '{}' ({}), as the scenario resolves it:\n", o.name, o.type());
  s += SpecToml(toml, "[[observer]]", o.name);
  s += std::visit(
      Overloaded{[&](const LuenbergerLaw& l) {
                   return fmt::format("Gain L:\n{}Error poles of the design: {}\n",
                                      MatrixText(*l.L),
                                      linear::FormatComplexList(o.luenberger()->poles));
                 },
                 [&](const TsObserverLaw& l) { return CertificateText(l.design->fuzzy); }},
      o.law());
  return s + "Run as " + form + "\n";
}

std::string ProvenanceText(const ExportUnit& unit, const scenario::Scenario& scenario,
                           const ControllerDesign& c, const ObserverDesign* o,
                           const std::string& observer_form, const codegen::Provenance& from) {
  const std::string toml = scenario::ToToml(scenario);
  std::string s = fmt::format(
      "Generated by armctl export, {}, from scenario '{}'\n({}).\nDo not edit: export again "
      "after changing the scenario.\n\n",
      from.tool, scenario.name, from.scenario_source);
  s += fmt::format("Sample time {} s ({}).\n", unit.sample_time, unit.sample_time_from);
  s += unit.torque_limit
           ? fmt::format("Torque limit |u1| <= {} N m, |u2| <= {} N m ({}).\n",
                         (*unit.torque_limit)(0), (*unit.torque_limit)(1), unit.torque_limit_from)
           : "No torque limit (none of the scenario's simulations of it has one).\n";
  s += "\n" + ControllerText(c, toml);
  if (o != nullptr) s += "\n" + ObserverText(*o, toml, observer_form);
  s += "\nThe arm it was designed for:\n" + TableToml(toml, "[plant]");
  if (c.pdc() != nullptr && c.pdc()->fuzzy.robust_vertices > 0) {
    s += "\nand every arm of the box it is robust over:\n" + TableToml(toml, "[uncertainty]");
  }
  return s;
}

// ---- the files -------------------------------------------------------------------------------

std::string HeaderFile(const ExportUnit& unit, const ControllerDesign& c,
                       const std::string& provenance) {
  const std::string what =
      unit.observer ? fmt::format("controller '{}' with observer '{}'", c.name, *unit.observer)
                    : fmt::format("controller '{}'", c.name);
  const std::string y_doc =
      unit.readings == 4
          ? (unit.observer ? "y: [q1, q2, dq1, dq2] (rad, rad/s): the encoders' angles feed the\n"
                             "   observer, the four numbers its premises (measured velocities)"
                           : "y: the state [q1, q2, dq1, dq2] (rad, rad/s), q measured from "
                             "upright,\n   q2 relative to link 1")
          : "y: the measured output y = C x = [q1, q2] (rad)";
  // The operating point the unit starts its estimate at, and the torque that holds it there.
  const Eigen::Vector4d x0 = c.operating_point();
  const Eigen::Vector2d u0 = std::visit(
      Overloaded{[](const AffineLaw& l) { return Eigen::Vector2d(l.u0); },
                 [&](const PdGravityLaw& l) {
                   return Eigen::Vector2d(model::GravityVector(l.design->arm, x0.head<2>()));
                 },
                 [](const PdcLaw& l) {
                   return Eigen::Vector2d(model::GravityVector(l.design->ts_model->parameters(),
                                                               Eigen::Vector2d::Zero()));
                 }},
      c.law());
  std::string h = "/* " + unit.name + ".h: " + CommentSafe(what) + ", as C99.\n *\n";
  h += CommentLines(provenance);
  h += Expand(
      " *\n"
      " * API. Call @N@_init (or @N@_init_estimate) once, then @N@_step once per sample,\n"
      " * every @N@_SAMPLE_TIME seconds, with the reading taken at that sample; apply u at once\n"
      " * and hold it until the next sample. No allocation, no global state: one @N@_state per\n"
      " * controlled arm. Only <math.h> (sin, cos) and <stddef.h> are used.\n"
      " *\n"
      " * Precision: double, or float when @N@_USE_FLOAT is defined where @N@.c is compiled\n"
      " * (every table and operation in single precision, unit roundoff 6e-8). armctl's tests\n"
      " * state and check that the float build's torque is within @N@_FLOAT_TORQUE_ABS +\n"
      " * @N@_FLOAT_TORQUE_REL |u| N m of the double build's for the same readings (u the\n"
      " * double's torque) over closed-loop runs of the shipped scenarios.\n"
      " */\n"
      "#ifndef @N@_H_\n"
      "#define @N@_H_\n"
      "\n"
      "#include <stddef.h>\n"
      "\n"
      "#ifdef __cplusplus\n"
      "extern \"C\" {\n"
      "#endif\n"
      "\n"
      "#ifdef @N@_USE_FLOAT\n"
      "typedef float @N@_real;\n"
      "#else\n"
      "typedef double @N@_real;\n"
      "#endif\n"
      "\n",
      unit.name);
  h += fmt::format("#define {}_SAMPLE_TIME {} /* s */\n", unit.name, Literal(unit.sample_time));
  h += fmt::format("#define {}_NY {} /* readings per sample */\n", unit.name, unit.readings);
  h += fmt::format("#define {}_NU 2 /* torques per sample, N m */\n", unit.name);
  h += fmt::format(
      "/* The operating point the controller regulates to: state [rad, rad, rad/s, rad/s] and\n"
      " * torque [N m] (usable as initialisers: static const double x0[4] = "
      "{}_OPERATING_STATE;). */\n",
      unit.name);
  h += fmt::format("#define {}_OPERATING_STATE {}\n", unit.name, Initializer(x0, ""));
  h += fmt::format("#define {}_OPERATING_TORQUE {}\n", unit.name, Initializer(u0, ""));
  if (unit.torque_limit) {
    h += fmt::format("#define {}_TORQUE_LIMIT {} /* N m, |u_i| <= limit_i */\n", unit.name,
                     Initializer(*unit.torque_limit, ""));
  }
  h += fmt::format("#define {}_FLOAT_TORQUE_REL {}\n#define {}_FLOAT_TORQUE_ABS {} /* N m */\n",
                   unit.name, Literal(kFloatTorqueRel), unit.name, Literal(kFloatTorqueAbs));
  h += Expand(
      "\n"
      "/* What the controller remembers between samples. */\n"
      "typedef struct {\n"
      "  @N@_real xhat[4];        /* state estimate [rad, rad, rad/s, rad/s] (with an observer) "
      "*/\n"
      "  @N@_real u_prev[2];      /* torque of the previous sample, N m */\n"
      "  @N@_real y_prev[@N@_NY]; /* reading of the previous sample */\n"
      "  unsigned long samples;   /* samples taken since init (wraps around) */\n"
      "  int started;             /* 0 until the first sample */\n"
      "} @N@_state;\n"
      "\n"
      "/* Resets s; the estimate starts at the operating point. */\n"
      "void @N@_init(@N@_state* s);\n"
      "\n"
      "/* Resets s with the estimate starting at xhat0 [rad, rad, rad/s, rad/s] (ignored without\n"
      " * an observer). */\n"
      "void @N@_init_estimate(@N@_state* s, const @N@_real xhat0[4]);\n"
      "\n"
      "/* One sample: from the reading y[@N@_NY], the torques u[2] (N m) to apply until the next\n"
      " * sample.\n",
      unit.name);
  h += CommentLines(y_doc);
  h += Expand(
      " */\n"
      "void @N@_step(@N@_state* s, const @N@_real y[@N@_NY], @N@_real u[2]);\n"
      "\n"
      "#ifdef __cplusplus\n"
      "}\n"
      "#endif\n"
      "\n"
      "#endif /* @N@_H_ */\n",
      unit.name);
  return h;
}

std::string SourceFile(const ExportUnit& unit, const Code& feedback, const ObserverCode* observer) {
  std::string s = Expand(
      "/* @N@.c: generated by armctl export; see @N@.h for what it is and where it came from. */\n"
      "#include \"@N@.h\"\n"
      "\n"
      "#include <math.h>\n"
      "\n"
      "#ifdef @N@_USE_FLOAT\n"
      "#define @N@_SIN(x) sinf(x)\n"
      "#define @N@_COS(x) cosf(x)\n"
      "#else\n"
      "#define @N@_SIN(x) sin(x)\n"
      "#define @N@_COS(x) cos(x)\n"
      "#endif\n"
      "/* A constant in the build's precision. */\n"
      "#define @N@_R(x) ((@N@_real)(x))\n"
      "\n",
      unit.name);
  std::string tables = feedback.tables + (observer ? observer->code.tables : "");
  if (unit.torque_limit) tables += Table("torque_limit", "[2]", *unit.torque_limit);
  s += Expand(tables, unit.name) + "\n";
  const bool gravity = feedback.gravity ||
                       (observer && observer->code.tables.find("obs_gravity") != std::string::npos);
  if (gravity) s += Expand(kGravityFunction, unit.name) + "\n";
  if (observer) s += Expand(observer->code.functions, unit.name) + "\n";
  s += Expand(feedback.functions, unit.name) + "\n";
  s += Expand(
      "void @N@_init(@N@_state* s) {\n"
      "  const @N@_real x0[4] = @N@_OPERATING_STATE;\n"
      "  @N@_init_estimate(s, x0);\n"
      "}\n"
      "\n"
      "void @N@_init_estimate(@N@_state* s, const @N@_real xhat0[4]) {\n"
      "  int i;\n"
      "  for (i = 0; i < 4; ++i) s->xhat[i] = xhat0[i];\n"
      "  for (i = 0; i < 2; ++i) s->u_prev[i] = @N@_R(0.0);\n"
      "  for (i = 0; i < @N@_NY; ++i) s->y_prev[i] = @N@_R(0.0);\n"
      "  s->samples = 0;\n"
      "  s->started = 0;\n"
      "}\n"
      "\n"
      "void @N@_step(@N@_state* s, const @N@_real y[@N@_NY], @N@_real u[2]) {\n"
      "  int i;\n",
      unit.name);
  if (observer) {
    s += Expand(
        "  if (s->started) {\n"
        "    @N@_observer_update(s, y);\n"
        "  } else {\n"
        "    @N@_observer_start(s, y);\n"
        "  }\n"
        "  @N@_feedback(s->xhat, u);\n",
        unit.name);
  } else {
    s += Expand("  @N@_feedback(y, u);\n", unit.name);
  }
  if (unit.torque_limit) {
    s += Expand(
        "  for (i = 0; i < 2; ++i) {\n"
        "    if (u[i] < -@N@_torque_limit[i]) u[i] = -@N@_torque_limit[i];\n"
        "    if (u[i] > @N@_torque_limit[i]) u[i] = @N@_torque_limit[i];\n"
        "  }\n",
        unit.name);
  }
  s += Expand(
      "  for (i = 0; i < 2; ++i) s->u_prev[i] = u[i];\n"
      "  for (i = 0; i < @N@_NY; ++i) s->y_prev[i] = y[i];\n"
      "  s->samples += 1;\n"
      "  s->started = 1;\n"
      "}\n",
      unit.name);
  return s;
}

}  // namespace

CFiles ExportC(const ExportUnit& unit, const scenario::Scenario& scenario,
               const ControllerDesign& controller, const ObserverDesign* observer,
               const codegen::Provenance& provenance) {
  const Code feedback = FeedbackCode(controller);
  std::optional<ObserverCode> observer_code;
  if (observer != nullptr) observer_code = ObserverCodeOf(*observer, unit.sample_time);
  const std::string from = ProvenanceText(unit, scenario, controller, observer,
                                          observer_code ? observer_code->form : "", provenance);
  CFiles files;
  files.header = HeaderFile(unit, controller, from);
  files.source = SourceFile(unit, feedback, observer_code ? &*observer_code : nullptr);
  return files;
}

}  // namespace armctl::codegen
