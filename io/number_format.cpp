#include "io/number_format.h"

#include <charconv>
#include <system_error>

namespace scatter::io {

void appendDouble(std::string& out, double value) {
  // 32 characters hold the longest shortest form of a double ("-2.2250738585072014e-308" is 24).
  char buffer[32];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof buffer, value);
  // Cannot fail with this buffer size; keep the output well-formed if it ever did.
  if (r.ec != std::errc{}) {
    out += "nan";
    return;
  }
  out.append(buffer, r.ptr);
}

std::string formatDouble(double value) {
  std::string s;
  appendDouble(s, value);
  return s;
}

}  // namespace scatter::io
