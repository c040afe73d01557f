#include "io/mesh_header_check.h"

#include <fstream>
#include <limits>
#include <vector>

namespace scatter::io {
namespace {

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

// Products and sums that stick at the maximum instead of wrapping: a declared count can be
// anything, and a wrapped product could pass the comparison.
std::uint64_t times(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > kSaturated / a) return kSaturated;
  return a * b;
}
std::uint64_t plus(std::uint64_t a, std::uint64_t b) { return a > kSaturated - b ? kSaturated : a + b; }

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
bool isDigit(char c) { return c >= '0' && c <= '9'; }

// A decimal count (digits only), saturating; nothing when there are no digits.
std::optional<std::uint64_t> parseCount(std::string_view token) {
  if (token.empty()) return std::nullopt;
  std::uint64_t value = 0;
  for (char c : token) {
    if (!isDigit(c)) return std::nullopt;
    value = plus(times(value, 10), static_cast<std::uint64_t>(c - '0'));
  }
  return value;
}

// Tokens of an OFF file as assimp's reader sees them: whitespace-separated, with lines that
// start with '#' skipped as comments.
class OffTokens {
 public:
  explicit OffTokens(std::string_view text) : text_(text) {}
  std::string_view next() {
    for (;;) {
      while (at_ < text_.size() && isSpace(text_[at_])) ++at_;
      if (at_ < text_.size() && text_[at_] == '#') {
        while (at_ < text_.size() && text_[at_] != '\n') ++at_;
        continue;
      }
      break;
    }
    const std::size_t begin = at_;
    while (at_ < text_.size() && !isSpace(text_[at_])) ++at_;
    return text_.substr(begin, at_ - begin);
  }
  std::size_t offset() const { return at_; }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
};

std::string countsNeedMore(std::string_view format, const std::string& declared, std::uint64_t need,
                           std::uint64_t have) {
  return "its " + std::string(format) + " header declares " + declared +
         ", which need at least " + std::to_string(need) + " bytes, but only " +
         std::to_string(have) +
         " follow the header (assimp would allocate them all before reading any)";
}

std::optional<std::string> offProblem(std::string_view head, std::uint64_t fileBytes,
                                      bool offExtension) {
  OffTokens tokens(head);
  std::string_view first = tokens.next();
  std::uint64_t dimensions = 3;
  std::string_view verticesToken;
  const std::size_t off = first.rfind("OFF");
  if (off != std::string_view::npos && off + 3 == first.size() &&
      first.substr(0, off).find_first_not_of("STCN4n") == std::string_view::npos) {
    if (first.substr(0, off).find('n') != std::string_view::npos) {  // nOFF: the dimension next
      const auto d = parseCount(tokens.next());
      if (!d) return std::nullopt;
      dimensions = *d;
    }
    verticesToken = tokens.next();
  } else if (offExtension && !first.empty() && isDigit(first[0])) {
    verticesToken = first;  // no keyword, which the format allows
  } else {
    return std::nullopt;
  }
  const auto vertices = parseCount(verticesToken);
  const auto faces = parseCount(tokens.next());
  if (!vertices || !faces) return std::nullopt;
  const std::uint64_t after = tokens.offset();
  const std::uint64_t have = fileBytes > after ? fileBytes - after : 0;
  // Each value at least one digit and one separator, bar the file's very last value.
  std::uint64_t need = plus(times(times(*vertices, std::max<std::uint64_t>(dimensions, 1)), 2),
                            times(*faces, 2));
  if (need > 0 && need != kSaturated) --need;
  if (need <= have) return std::nullopt;
  return countsNeedMore("OFF",
                        std::to_string(*vertices) + " vertices and " + std::to_string(*faces) +
                            " faces",
                        need, have);
}

// Bytes a binary PLY value of this type takes; 0 for a type this check does not know.
std::uint64_t plyTypeBytes(std::string_view type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32" || type == "float" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  while (at < line.size()) {
    while (at < line.size() && isSpace(line[at])) ++at;
    const std::size_t begin = at;
    while (at < line.size() && !isSpace(line[at])) ++at;
    if (at > begin) out.push_back(line.substr(begin, at - begin));
  }
  return out;
}

std::optional<std::string> plyProblem(std::string_view head, std::uint64_t fileBytes) {
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::uint64_t minBytes = 0;  // per element
  };
  std::vector<Element> elements;
  bool ascii = false, sawFormat = false;
  std::size_t at = 0;
  for (int line = 0;; ++line) {
    const std::size_t end = head.find('\n', at);
    if (end == std::string_view::npos) return std::nullopt;  // header not all in `head`
    const std::vector<std::string_view> w = words(head.substr(at, end - at));
    at = end + 1;
    if (line == 0) {
      if (w.size() != 1 || w[0] != "ply") return std::nullopt;
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format" && w.size() >= 2) {
      sawFormat = true;
      ascii = w[1] == "ascii";
      if (!ascii && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")
        return std::nullopt;
    } else if (w[0] == "element" && w.size() >= 3) {
      const auto count = parseCount(w[2]);
      if (!count) return std::nullopt;
      elements.push_back({std::string(w[1]), *count, 0});
    } else if (w[0] == "property" && w.size() >= 3 && !elements.empty()) {
      // A list takes at least its count; a scalar its value.
      const std::string_view type = w[1] == "list" ? w[2] : w[1];
      const std::uint64_t bytes = ascii ? 2 : plyTypeBytes(type);
      if (bytes == 0) return std::nullopt;
      elements.back().minBytes += bytes;
    } else {
      return std::nullopt;  // not a header line this check knows: assimp decides
    }
  }
  if (!sawFormat) return std::nullopt;
  std::uint64_t need = 0;
  std::string declared;
  for (const Element& e : elements) {
    need = plus(need, times(e.count, e.minBytes));
    if (!declared.empty()) declared += ", ";
    declared += std::to_string(e.count) + " " + e.name;
  }
  if (ascii && need > 0 && need != kSaturated) --need;  // no separator after the last value
  const std::uint64_t have = fileBytes > at ? fileBytes - at : 0;
  if (need <= have) return std::nullopt;
  return countsNeedMore("PLY", declared + " elements", need, have);
}

}  // namespace

std::optional<std::string> declaredCountsProblem(std::string_view head, std::uint64_t fileBytes,
                                                 bool offExtension) {
  if (head.substr(0, 4) == "ply\n" || head.substr(0, 5) == "ply\r\n") return plyProblem(head, fileBytes);
  return offProblem(head, fileBytes, offExtension);
}

std::optional<std::string> declaredCountsProblem(const std::filesystem::path& file) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) return std::nullopt;  // assimp reports the unreadable file
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  // Headers are short; one that does not end within this many bytes is left to assimp.
  constexpr std::size_t kHeadBytes = 1 << 16;
  std::string head(static_cast<std::size_t>(std::min<std::uintmax_t>(size, kHeadBytes)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::string extension = file.extension().string();
  for (char& c : extension) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return declaredCountsProblem(head, size, extension == ".off");
}

}  // namespace scatter::io
