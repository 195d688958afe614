#pragma once
/// The one form of every refusal of a value a user gave (a config field, a command-line option):
/// "<field> = <value>: <rule>", as InvalidArgument (exit 2). E.g.
///   search[1] (kq2).lower = 5: must be < upper = 3
///   --threads = 0: must be in [1, 1024]
/// The checks below (after Ceres' OPTION_GE family) return Ok or that message; numbers print as
/// the shortest text that reads back to the same double (1e-06, not 9.9999999999999995e-07).

#include <cstdint>
#include <string>
#include <string_view>

#include "common/status.hpp"

namespace dptune {

/// The shortest decimal text that reads back (strtod) as exactly v: "5", "0.729", "1e-06", "inf",
/// "-inf", "nan". For messages and for the results files (~10x faster than printf's %.17g).
std::string ExactNumber(double v);
void AppendExactNumber(std::string& out, double v);

/// "<field> = <value>: <rule>" as InvalidArgument.
Status FieldError(std::string_view field, std::string_view value, std::string_view rule);
Status FieldError(std::string_view field, double value, std::string_view rule);

/// Ok when lo <= value <= hi, else "<field> = <value>: must be in [lo, hi]<note>".
Status CheckFieldInRange(std::string_view field, int64_t value, int64_t lo, int64_t hi,
                         std::string_view note = "");
/// Ok when value >= lo, else "<field> = <value>: must be >= lo<note>".
Status CheckFieldAtLeast(std::string_view field, int64_t value, int64_t lo,
                         std::string_view note = "");

}  // namespace dptune
