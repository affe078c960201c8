// libFuzzer harness: a motion file as armctl identify reads it (ident::ParseMotionCsv, as the
// 2-link arm's and as a 3-joint robot's), then the identification of what parses as the
// first; the same text as a run's sampled reference of 2 joints, and its spline at a few times. A
// crash, a sanitizer report, a hang, an exception other than the documented DataError, or an
// estimate that claims to be trustworthy while a value or standard deviation is not finite, is a
// finding.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "armctl/ident/identification.hpp"
#include "armctl/ident/motion_data.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "scenario/reference_file.hpp"

namespace {

void Abort(const char* what) {
  std::fprintf(stderr, "finding: %s\n", what);
  std::abort();
}

// Identification costs about the samples times the window search: a bound keeps each input
// within the run's timeout.
constexpr long kMaxIdentifiedSamples = 20000;

// As a sampled reference: read whole or refused on one line; what is read is finite everywhere.
void FuzzReference(std::string_view text) {
  try {
    const armctl::control::SplineReference r =
        armctl::scenario::internal::ParseReferenceCsv(text, "fuzz.csv", 2);
    const Eigen::Index m = r.knots.size();
    for (const double t : {r.knots(0) - 1.0, r.knots(0), 0.5 * (r.knots(0) + r.knots(m - 1)),
                           r.knots(m - 1), r.knots(m - 1) + 1.0}) {
      const armctl::control::DesiredMotion d =
          armctl::control::DesiredAt(armctl::control::JointReference(r), t);
      if (!d.q.allFinite() || !d.qd.allFinite() || !d.qdd.allFinite()) {
        Abort("a reference read whole that is not finite between its samples");
      }
    }
  } catch (const armctl::io::CsvError& e) {
    if (std::string_view(e.what()).find('\n') != std::string_view::npos) {
      Abort("a refusal of more than one line");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  FuzzReference(text);
  // As a robot's file of three joints (t, q1..q3, u1..u3): read, or refused on one line.
  try {
    const armctl::ident::MotionData three = armctl::ident::ParseMotionCsv(text, "fuzz.csv", 3);
    if (three.q.cols() != 3 || !three.q.allFinite() || !three.u.allFinite()) {
      Abort("a robot's file read with other columns or values that are not finite");
    }
  } catch (const armctl::ident::DataError& e) {
    if (std::string_view(e.what()).find('\n') != std::string_view::npos) {
      Abort("a refusal of more than one line");
    }
  }
  armctl::ident::MotionData motion;
  try {
    motion = armctl::ident::ParseMotionCsv(text, "fuzz.csv");
  } catch (const armctl::ident::DataError& e) {
    if (std::string_view(e.what()).find('\n') != std::string_view::npos) {
      Abort("a refusal of more than one line");
    }
    return 0;
  }
  if (!motion.t.allFinite() || !motion.q.allFinite() || !motion.u.allFinite()) {
    Abort("a non-finite value was read as data");
  }
  if (motion.t.size() > kMaxIdentifiedSamples) return 0;
  try {
    const armctl::ident::Identification id =
        armctl::ident::Identify({motion}, armctl::model::ArmParameters{});
    if (!id.ill_conditioned && (!id.value.allFinite() || !id.std.allFinite())) {
      Abort("a trusted estimate with a value or a standard deviation that is not finite");
    }
    if (id.value.hasNaN()) Abort("a NaN estimate");
  } catch (const armctl::ident::DataError&) {
    // bad data, named: the documented refusal
  }
  return 0;
}
