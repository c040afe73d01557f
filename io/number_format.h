// Number formatting for every output of scatter (docs/interface.md, "Numbers"): each double is
// written in its shortest round-trip form, so that parsing the text gives back the same double
// and the conservation laws stay verifiable from outside.
//
// CSV goes through formatDouble/appendDouble here (std::to_chars without a precision: the
// shortest string that std::from_chars/strtod read back as the same value; plain or exponent
// notation, whichever is shorter, e.g. "0.1", "1e-05", "-0", "5e-324").
//
// JSON goes through nlohmann::json::dump, which writes doubles with its own Grisu2-based
// to_chars: round-trip exact as well (tests/io/number_format_test.cpp checks both over random
// and extreme doubles), differing from ours only in spelling ("1.0" for 1, "1e+300").
// Non-finite values have no JSON form (nlohmann writes null); the writers never see them,
// because the simulation stops with SimulationError first.
#pragma once

#include <string>

namespace scatter::io {

// Shortest round-trip text of `value` (non-finite values give "inf", "-inf" or "nan").
std::string formatDouble(double value);

// The same, appended to `out` (no allocation beyond the growth of `out`).
void appendDouble(std::string& out, double value);

}  // namespace scatter::io
