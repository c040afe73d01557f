// io::prettyJson spells every scalar as nlohmann's dump() does (it appends numbers in place),
// and io::PrettyObjectWriter writes, field by field, exactly the text prettyJson writes for
// the same object: scalars of every kind, nested objects, flat and empty arrays, arrays of
// objects (also objects holding arrays of objects, and empty ones), keys that need escaping;
// and over random documents of that shape from a fixed seed.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "io/json_output.h"

namespace scatter::io {
namespace {

// The writer's text for `doc`: each field as a field, except arrays of objects (and empty
// arrays), which go element by element through arrayField.
std::string writtenByFields(const OrderedJson& doc) {
  std::string text;
  PrettyObjectWriter out(text);
  for (const auto& [key, value] : doc.items()) {
    const bool ofObjects = value.is_array() && (value.empty() || value.front().is_object());
    if (ofObjects)
      out.arrayField(key, value.size(), [&](std::size_t i) { return value[i]; });
    else
      out.field(key, value);
  }
  out.finish();
  return text;
}

TEST(PrettyObjectWriter, SameTextAsPrettyJsonForEveryKindOfField) {
  OrderedJson doc;
  doc["scene"] = "a \"quoted\"\nname";
  doc["count"] = 72200;
  doc["negative"] = -3;
  doc["big"] = std::numeric_limits<std::uint64_t>::max();
  doc["time"] = 0.1 + 0.2;
  doc["tiny"] = 5e-324;
  doc["flag"] = true;
  doc["nothing"] = nullptr;
  doc["position"] = {0.1, -0.0, 2.5};
  doc["empty_flat"] = OrderedJson::array();
  doc["empty_object"] = OrderedJson::object();
  doc["nested"] = {{"initial", 1.0}, {"final", {{"x", OrderedJson::array({1, 2})}}}};
  doc["bodies"] = OrderedJson::array();
  for (int i = 0; i < 3; ++i)
    doc["bodies"].push_back({{"name", "b" + std::to_string(i)},
                             {"velocity", {i * 0.5, 0.0, -1e300}},
                             {"parts", OrderedJson::array({{{"k", i}}, OrderedJson::object()})}});
  doc["no_contacts"] = OrderedJson::array();
  doc["ke\ty"] = "tab in the key";
  EXPECT_EQ(writtenByFields(doc), prettyJson(doc));

  OrderedJson one;
  one["only"] = OrderedJson::array({{{"a", 1}}});
  EXPECT_EQ(writtenByFields(one), prettyJson(one));
  std::string empty;
  PrettyObjectWriter none(empty);
  none.finish();
  EXPECT_EQ(empty, prettyJson(OrderedJson::object()));
}

// Every scalar is spelled as nlohmann's dump() spells it (the writer appends numbers in place
// instead of calling dump() for each): doubles from random bit patterns (subnormals, huge and
// tiny exponents, both zeros), integral values either side of the switch to exponent form,
// infinity and NaN (written null), integers at their limits, strings that need escaping and
// ones in UTF-8.
TEST(PrettyJson, ScalarsAreSpelledAsDumpSpellsThem) {
  std::mt19937_64 rng(777);
  std::vector<OrderedJson> values;
  for (int i = 0; i < 1000000; ++i) {
    std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    values.emplace_back(x);
  }
  for (double x : {0.0, -0.0, 1.0, -1.0, 0.1, 1e15, 1e16, 1e17, 123456789012345678.0, 1e-5, 1e-7,
                   5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 9007199254740993.0,
                   std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
    values.emplace_back(x);
  for (double scale = 1e-20; scale < 1e25; scale *= 10.0)
    for (double m : {1.0, 1.5, 9.999999999999998}) values.emplace_back(m * scale);
  values.emplace_back(std::numeric_limits<std::int64_t>::min());
  values.emplace_back(std::numeric_limits<std::int64_t>::max());
  values.emplace_back(std::numeric_limits<std::uint64_t>::max());
  values.emplace_back(0);
  values.emplace_back(-7);
  for (const char* text : {"plain", "", "quote \" and backslash \\", "tab\tnewline\n",
                           "\x01 control", "caf\xc3\xa9", "\x7f del"})
    values.emplace_back(text);
  values.emplace_back(true);
  values.emplace_back(false);
  values.emplace_back(nullptr);
  for (const OrderedJson& v : values) {
    ASSERT_EQ(prettyJson(v), v.dump() + "\n") << v.dump();
    const OrderedJson flat = OrderedJson::array({v, v});
    ASSERT_EQ(prettyJson(flat), "[" + v.dump() + ", " + v.dump() + "]\n");
  }
}

OrderedJson randomValue(std::mt19937_64& rng, int depth) {
  std::uniform_int_distribution<int> kind(0, depth > 2 ? 4 : 7);
  switch (kind(rng)) {
    case 0: return std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
    case 1: return static_cast<int>(rng() % 1000);
    case 2: return (rng() & 1) != 0;
    case 3: return "s" + std::to_string(rng() % 100);
    case 4: return nullptr;
    case 5: {
      OrderedJson a = OrderedJson::array();
      const int n = static_cast<int>(rng() % 4);
      for (int i = 0; i < n; ++i) a.push_back(randomValue(rng, depth + 1));
      return a;
    }
    default: {
      OrderedJson o = OrderedJson::object();
      const int n = static_cast<int>(rng() % 4);
      for (int i = 0; i < n; ++i) o["k" + std::to_string(i)] = randomValue(rng, depth + 1);
      return o;
    }
  }
}

TEST(PrettyObjectWriter, SameTextAsPrettyJsonOverRandomDocuments) {
  std::mt19937_64 rng(20261220);
  for (int trial = 0; trial < 500; ++trial) {
    OrderedJson doc = OrderedJson::object();
    const int fields = static_cast<int>(rng() % 6);
    for (int f = 0; f < fields; ++f) {
      OrderedJson value;
      if (rng() % 3 == 0) {  // an array of objects, as the bodies and contacts are
        value = OrderedJson::array();
        const int n = static_cast<int>(rng() % 4);
        for (int i = 0; i < n; ++i) {
          OrderedJson o = OrderedJson::object();
          const int keys = 1 + static_cast<int>(rng() % 3);
          for (int k = 0; k < keys; ++k) o["e" + std::to_string(k)] = randomValue(rng, 1);
          value.push_back(o);
        }
      } else {
        value = randomValue(rng, 0);
      }
      doc["f" + std::to_string(f)] = value;
    }
    ASSERT_EQ(writtenByFields(doc), prettyJson(doc)) << doc.dump();
  }
}

}  // namespace
}  // namespace scatter::io
