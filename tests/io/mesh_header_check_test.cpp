// io::declaredCountsProblem: an OFF or PLY header that declares more elements than the rest of
// the file can hold is refused before assimp allocates them, to the byte: the least file
// that could hold the declared elements passes, one byte less is refused. The OFF and PLY
// variants are covered (keyword prefixes, no keyword, comments, ascii and both binaries,
// list properties, CR LF). Counts too large for 64 bits saturate instead of wrapping. Headers
// the check does not know are left to assimp. Of assimp's own models, only the memory bomb
// and one truncated PLY are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "io/mesh_header_check.h"

namespace scatter::io {
namespace {

namespace fs = std::filesystem;

// The verdict for a header followed by `body` bytes.
bool refused(const std::string& header, std::uint64_t body, bool offExtension = false) {
  return declaredCountsProblem(header, header.size() + body, offExtension).has_value();
}

// 8 vertices of 3 values at 2 bytes each, 6 faces of at least 2 bytes, less the last
// separator.
constexpr std::uint64_t kCubeNeed = 8 * 3 * 2 + 6 * 2 - 1;

TEST(MeshHeaderCheck, OffCountsAgainstTheFileToTheByte) {
  // The counts' token ends the header the check reads; what follows is the body.
  const std::string header = "OFF\n8 6";
  EXPECT_FALSE(refused(header, kCubeNeed));
  EXPECT_TRUE(refused(header, kCubeNeed - 1));
  EXPECT_FALSE(refused(header, 10 * kCubeNeed));
  // A whole file of the least size: one-character values. The edge count (" 0\n") is
  // counted as body, so the bound is a lower one by those 3 bytes.
  std::string cube = "OFF\n8 6 0\n";
  for (int v = 0; v < 8; ++v) cube += "0 0 0\n";
  for (int f = 0; f < 5; ++f) cube += "0\n";
  cube += "0";
  EXPECT_FALSE(declaredCountsProblem(cube, cube.size(), false).has_value());
  EXPECT_FALSE(declaredCountsProblem(cube, cube.size() - 3, false).has_value());
  EXPECT_TRUE(declaredCountsProblem(cube, cube.size() - 4, false).has_value());
}

TEST(MeshHeaderCheck, OffKeywordVariantsCommentsAndNoKeyword) {
  for (const char* keyword : {"OFF", "COFF", "NOFF", "CNOFF", "STOFF", "4OFF", "STCN4OFF"}) {
    const std::string header = std::string(keyword) + "\n8 6";
    EXPECT_FALSE(refused(header, kCubeNeed)) << keyword;
    EXPECT_TRUE(refused(header, kCubeNeed - 1)) << keyword;
  }
  // nOFF: the dimension comes first, and a 2-dimensional vertex needs 4 bytes.
  EXPECT_FALSE(refused("nOFF 2 8 6", 8 * 2 * 2 + 6 * 2 - 1));
  EXPECT_TRUE(refused("nOFF 2 8 6", 8 * 2 * 2 + 6 * 2 - 2));
  // Comment lines anywhere before the counts, as assimp's reader skips them.
  EXPECT_TRUE(refused("# a cube\nOFF\n# counts next\n8 6", kCubeNeed - 1));
  EXPECT_FALSE(refused("# a cube\nOFF\n# counts next\n8 6", kCubeNeed));
  // No keyword, which the format allows: counts first, recognised by the .off extension only.
  EXPECT_TRUE(refused("8 6", kCubeNeed - 1, true));
  EXPECT_FALSE(refused("8 6", kCubeNeed - 1, false));
  // Not OFF at all: left to assimp whatever follows.
  EXPECT_FALSE(refused("solid OFF\n8 6", 0));
  EXPECT_FALSE(refused("OFFSET 8 6", 0));
  EXPECT_FALSE(refused("OFF\neight 6", 0));
}

TEST(MeshHeaderCheck, CountsBeyondSixtyFourBitsSaturate) {
  // 2^64 - 1 vertices, and a count of 30 digits: wrapped, either could look small.
  EXPECT_TRUE(refused("OFF\n18446744073709551615 1", 1000));
  EXPECT_TRUE(refused("OFF\n123456789012345678901234567890 1", 1000));
  EXPECT_TRUE(refused("OFF\n1 123456789012345678901234567890", 1000));
  // assimp's reader would wrap 2^32 + 8 to 8: the check does not.
  EXPECT_TRUE(refused("OFF\n4294967304 6", 10 * kCubeNeed));
  EXPECT_TRUE(refused("ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\n"
                      "property float x\nend_header\n",
                      1000));
}

TEST(MeshHeaderCheck, PlyAsciiAndBinaryToTheByte) {
  const std::string elements =
      "element vertex 8\nproperty float x\nproperty float y\nproperty double z\n"
      "element face 6\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string ascii = "ply\nformat ascii 1.0\ncomment made by hand\n" + elements;
  const std::uint64_t asciiNeed = 8 * 3 * 2 + 6 * 2 - 1;
  EXPECT_FALSE(refused(ascii, asciiNeed));
  EXPECT_TRUE(refused(ascii, asciiNeed - 1));
  // Binary: 4 + 4 + 8 bytes a vertex, at least the list's 1-byte count a face.
  const std::uint64_t binaryNeed = 8 * 16 + 6 * 1;
  for (const char* format : {"binary_little_endian", "binary_big_endian"}) {
    const std::string binary = "ply\nformat " + std::string(format) + " 1.0\n" + elements;
    EXPECT_FALSE(refused(binary, binaryNeed)) << format;
    EXPECT_TRUE(refused(binary, binaryNeed - 1)) << format;
  }
  // CR LF line ends, and the other type names.
  const std::string crlf =
      "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 8\r\nproperty float32 x\r\n"
      "property int16 y\r\nproperty uint8 z\r\nend_header\r\n";
  EXPECT_FALSE(refused(crlf, 8 * 7));
  EXPECT_TRUE(refused(crlf, 8 * 7 - 1));
}

TEST(MeshHeaderCheck, PlyHeadersTheCheckDoesNotKnowAreLeftToAssimp) {
  // A type it cannot size, a header with no end within what was read, no format line, an
  // element count that is not a number, a line it does not know.
  EXPECT_FALSE(refused("ply\nformat binary_little_endian 1.0\nelement vertex 1000000\n"
                       "property quad x\nend_header\n",
                       0));
  EXPECT_FALSE(refused("ply\nformat ascii 1.0\nelement vertex 1000000\nproperty float x\n", 0));
  EXPECT_FALSE(refused("ply\nelement vertex 1000000\nproperty float x\nend_header\n", 0));
  EXPECT_FALSE(refused("ply\nformat ascii 1.0\nelement vertex many\nend_header\n", 0));
  EXPECT_FALSE(refused("ply\nformat ascii 1.0\nelement vertex 1000000\nproperty float x\n"
                       "extension y\nend_header\n",
                       0));
  // The same headers, known, with the million vertices: refused.
  EXPECT_TRUE(refused("ply\nformat ascii 1.0\nelement vertex 1000000\nproperty float x\n"
                      "end_header\n",
                      0));
}

// Over assimp's own models: only invalid/OutOfMemory.off and PLY/pond.0.ply are refused.
// pond.0.ply declares 70,051 vertices of 31 bytes and holds 69 bytes fewer (assimp also fails
// on it).
TEST(MeshHeaderCheck, AssimpModelsOnlyTheBombAndATruncatedFileAreRefused) {
  const fs::path models = "/usr/share/assimp/models";
  if (!fs::is_directory(models)) GTEST_SKIP() << models << " not installed";
  std::set<std::string> refusedFiles;
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(models)) {
    if (!e.is_regular_file()) continue;
    ++checked;
    if (declaredCountsProblem(e.path()))
      refusedFiles.insert(fs::relative(e.path(), models).generic_string());
  }
  EXPECT_GT(checked, 100);
  std::set<std::string> expected;
  for (const char* f : {"invalid/OutOfMemory.off", "PLY/pond.0.ply"})
    if (fs::exists(models / f)) expected.insert(f);
  EXPECT_EQ(refusedFiles, expected);
}

}  // namespace
}  // namespace scatter::io
