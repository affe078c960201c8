#pragma once

// A design's result as its kind reports it, once: the facts `armctl design` prints, that its
// --json, summary.json's designs and Python's design() hold. Each kind fills one
// (src/strategies/<kind>/study.cpp, BriefOf); report/brief_report.hpp renders it as text and
// as JSON. Ceres's Solver::Summary::BriefReport is the model: one result, several views.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace armctl::study {

struct BriefFact;
/// A record of facts: one TS vertex (its A and B).
using BriefRecord = std::vector<BriefFact>;
/// A fact's value; std::monostate is null (a bound that was not asked for).
using BriefValue =
    std::variant<std::monostate, bool, int, double, std::string, std::vector<std::string>,
                 Eigen::VectorXd, Eigen::VectorXcd, Eigen::MatrixXd, std::vector<Eigen::MatrixXd>,
                 std::vector<BriefRecord>>;

struct BriefFact {
  BriefFact(std::string key, std::string label, BriefValue value, int precision = 6)
      : key(std::move(key)),
        label(std::move(label)),
        value(std::move(value)),
        precision(precision) {}

  std::string key;    ///< the JSON key; empty: in the text only
  std::string label;  ///< the text's label; empty: in the JSON only
  BriefValue value;
  int precision = 6;  ///< the text's significant digits (decimals of a matrix)
  std::string unit;   ///< after the value in the text ("N m/rad")
  std::string note;   ///< in parentheses after the value in the text ("stable")
};

struct BriefReport {
  std::string role;  ///< "controller" or "observer"
  std::string name;
  std::string type;     ///< the kind's type string
  std::string summary;  ///< the heading's detail: "linearised at q = [0, 0]"
  std::vector<BriefFact> facts;
  std::vector<std::string> warnings;

  /// Appends a fact; the reference sets its unit or note.
  BriefFact& Add(std::string key, std::string label, BriefValue value, int precision = 6) {
    return facts.emplace_back(std::move(key), std::move(label), std::move(value), precision);
  }
};

}  // namespace armctl::study
