#pragma once

// The two renderings of a design's brief report (study/brief_report.hpp): the text `armctl
// design` prints and the JSON of `armctl design --json`, summary.json and Python.

#include <nlohmann/json.hpp>
#include <string>

#include "armctl/study/brief_report.hpp"

namespace armctl::report {

/// Every fact with a key, by its key: numbers, strings, booleans, null, vectors as arrays,
/// matrices as arrays of rows, complex numbers as [re, im], records as objects; "warnings".
nlohmann::json ToJson(const study::BriefReport& brief);

/// "controller 'lqr1' (lqr, linearised at q = [0, 0])", then one line per labelled fact
/// (a matrix as rows), then the warnings.
std::string ToText(const study::BriefReport& brief);

}  // namespace armctl::report
