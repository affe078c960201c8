#include "armctl/report/json_export.hpp"

#include "armctl/io/json.hpp"

namespace armctl::report {

nlohmann::json ToJson(const study::LinearControllerDesign& d) {
  nlohmann::json j = {{"type", d.type},
                      {"K", io::MatrixToJson(d.K)},
                      {"closed_loop_poles", io::ComplexVectorToJson(d.closed_loop_poles)},
                      {"at", io::VectorToJson(d.linearization.x0.head<2>())},
                      {"warnings", d.warnings}};
  if (d.type == "lqr") {
    j["P"] = io::MatrixToJson(d.P);
    j["riccati_residual"] = d.riccati_residual;
  } else {
    j["requested_poles"] = io::ComplexVectorToJson(d.requested_poles);
    j["eigenvector_condition"] = d.eigenvector_condition;
    j["max_relative_pole_error"] = d.max_relative_pole_error;
  }
  return j;
}

nlohmann::json ToJson(const study::LinearObserverDesign& d) {
  nlohmann::json j = {{"type", d.type},
                      {"L", io::MatrixToJson(d.L)},
                      {"poles", io::ComplexVectorToJson(d.poles)},
                      {"at", io::VectorToJson(d.linearization.x0.head<2>())},
                      {"warnings", d.warnings}};
  if (d.type == "lqr") {
    j["P"] = io::MatrixToJson(d.P);
    j["riccati_residual"] = d.riccati_residual;
  } else {
    j["requested_poles"] = io::ComplexVectorToJson(d.requested_poles);
    j["eigenvector_condition"] = d.eigenvector_condition;
  }
  return j;
}

}  // namespace armctl::report
