// Element counts declared by a mesh file's header, checked against the file's size before
// assimp reads the file (issue 3 item 1; interface.md: bad input never hangs or takes the
// machine's memory).
//
// Assimp 5.2's OFF and PLY readers allocate what a header declares before they read a single
// element. Assimp's own invalid/OutOfMemory.off is 309 bytes and declares 353,535,235,358
// vertices; the count wraps to 1.35e9 and the reader fills 16 GB. A PLY that declares 10^9
// vertices fills 6 GB within 20 s. Every element takes some bytes of the file: in text, at least
// one character and a separator per value; in binary, its values' sizes. So a header that
// declares more elements than the rest of the file can hold is a bad file, and is reported as one.
//
// Other formats are left to assimp. Its binary STL reader already checks the facet count
// against the file size, and OBJ, glTF and 3MF size their arrays by what they have read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace scatter::io {

// What is wrong, as a phrase for InputError's problem, or nothing when the declared counts fit
// the file, when the file is neither OFF nor PLY, or when its header cannot be parsed (assimp
// then gives its own reason). An OFF file is one whose first token ends in "OFF" ([ST][C][N][4][n]OFF),
// or whose extension is .off. A PLY file is one whose first line is "ply".
std::optional<std::string> declaredCountsProblem(const std::filesystem::path& file);

// The same for a header already in memory: `head` holds the file's first bytes (all of the
// header), and `fileBytes` is the whole file's size. `offExtension` is true for a .off path.
std::optional<std::string> declaredCountsProblem(std::string_view head, std::uint64_t fileBytes,
                                                 bool offExtension);

}  // namespace scatter::io
