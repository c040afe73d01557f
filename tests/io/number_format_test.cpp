// Every number scatter writes reads back as the same double (docs/interface.md, "Numbers"):
// io::formatDouble for CSV, nlohmann's dump for JSON. Random bit patterns cover every exponent,
// subnormals included; the extremes are listed.
#include "io/number_format.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "io/json_output.h"

namespace scatter::io {
namespace {

std::vector<double> samples() {
  std::vector<double> v = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.1,
                           0.2,
                           0.30000000000000004,
                           1.0 / 3.0,
                           2.0 / 3.0,
                           1e23,
                           9007199254740993.0,
                           123456789012345678.0,
                           std::numeric_limits<double>::max(),
                           -std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::denorm_min(),
                           -std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::epsilon(),
                           std::nextafter(1.0, 2.0),
                           std::nextafter(1.0, 0.0),
                           std::nextafter(std::numeric_limits<double>::min(), 0.0),
                           2.2250738585072011e-308,
                           5e-324,
                           1.7976931348623157e308};
  std::mt19937_64 rng(20240531);
  // Uniform bit patterns: every exponent equally likely, subnormals one in 2048.
  for (int i = 0; i < 100000; ++i) {
    const double d = std::bit_cast<double>(rng());
    if (std::isfinite(d)) v.push_back(d);
  }
  // Subnormals specifically (exponent field zero).
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t bits = rng() & ((std::uint64_t{1} << 52) - 1);
    v.push_back(std::bit_cast<double>(bits | (rng() & (std::uint64_t{1} << 63))));
  }
  // Values of the size the simulations print.
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) v.push_back(unit(rng) * std::pow(10.0, (i % 40) - 20));
  return v;
}

bool sameDouble(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

TEST(NumberFormat, FormatDoubleRoundTrips) {
  for (double d : samples()) {
    const std::string s = formatDouble(d);
    char* end = nullptr;
    const double back = std::strtod(s.c_str(), &end);
    ASSERT_EQ(*end, '\0') << s;
    ASSERT_TRUE(sameDouble(back, d)) << s << " for " << d;
  }
}

TEST(NumberFormat, ShortestForm) {
  EXPECT_EQ(formatDouble(0.1), "0.1");
  EXPECT_EQ(formatDouble(1.0), "1");
  EXPECT_EQ(formatDouble(-0.0), "-0");
  EXPECT_EQ(formatDouble(1e-5), "1e-05");
  EXPECT_EQ(formatDouble(0.30000000000000004), "0.30000000000000004");
  EXPECT_EQ(formatDouble(5e-324), "5e-324");
  EXPECT_EQ(formatDouble(1.7976931348623157e308), "1.7976931348623157e+308");
  // Shortest: no string with fewer significant digits reads back as the same double.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 2000; ++i) {
    const double d = std::bit_cast<double>(rng());
    if (!std::isfinite(d) || d == 0.0) continue;
    const std::string s = formatDouble(d);
    // Plain notation of a large integer prints all its digits: fewest characters, not fewest
    // significant digits ("53165205877497296" beats "5.31652058774973e+16"); still exact.
    if (s.find_first_of(".e") == std::string::npos) continue;
    const std::string mantissa = s.substr(0, s.find('e'));
    const auto first = mantissa.find_first_of("123456789");
    const auto sig = std::count_if(mantissa.begin() + static_cast<long>(first), mantissa.end(),
                                   [](char c) { return c >= '0' && c <= '9'; });
    if (sig <= 1) continue;
    char shorter[64];
    std::snprintf(shorter, sizeof shorter, "%.*e", static_cast<int>(sig) - 2, d);
    EXPECT_FALSE(sameDouble(std::strtod(shorter, nullptr), d)) << s << " vs " << shorter;
  }
}

TEST(NumberFormat, AppendDoubleAppends) {
  std::string s = "t=";
  appendDouble(s, 0.25);
  s += ',';
  appendDouble(s, -3e100);
  EXPECT_EQ(s, "t=0.25,-3e+100");
}

// The JSON outputs rely on nlohmann's dump being round-trip exact too.
TEST(NumberFormat, NlohmannDumpRoundTrips) {
  const std::vector<double> v = samples();
  nlohmann::json array = nlohmann::json::array();
  for (double d : v) array.push_back(d);
  const nlohmann::json back = nlohmann::json::parse(array.dump());
  ASSERT_EQ(back.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    ASSERT_TRUE(sameDouble(back[i].get<double>(), v[i])) << array[i].dump();
  // And through the indented writer of summary.json and collide.
  OrderedJson doc;
  doc["numbers"] = OrderedJson::array();
  for (std::size_t i = 0; i < 1000; ++i) doc["numbers"].push_back(v[i]);
  const nlohmann::json pretty = nlohmann::json::parse(prettyJson(doc));
  for (std::size_t i = 0; i < 1000; ++i)
    ASSERT_TRUE(sameDouble(pretty["numbers"][i].get<double>(), v[i]));
}

}  // namespace
}  // namespace scatter::io
