#include "scene/mesh_file_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace radfmm {

namespace {

// Smallest ASCII vertex ("0 0 0" and a newline) and face (one count and a
// separator): what a declared count may take of the file at the least.
constexpr std::size_t kMinAsciiVertexBytes = 6;
constexpr std::size_t kMinAsciiFaceBytes = 2;
// Smallest ASCII PLY property: one digit and a separator.
constexpr std::size_t kMinAsciiPlyPropertyBytes = 2;
// Counts in mesh headers are read into int by OpenMesh.
constexpr long long kMaxCount = 2147483647;
// Binary STL (a de facto format, no standard): 80-byte header, uint32 triangle
// count, then 50 bytes a triangle: normal and three vertices as 12 float32,
// and a 2-byte attribute.
constexpr std::size_t kStlHeaderBytes = 84;
constexpr std::size_t kStlTriangleBytes = 50;
constexpr std::size_t kStlCountOffset = 80;
constexpr std::size_t kStlFirstVertexOffset = 12;
// Binary OFF: three int32 counts after the header line, little-endian as
// OpenMesh writes and reads them (without its Swap option; the format's
// description says big-endian).
constexpr std::size_t kOffBinaryCountBytes = 12;
constexpr std::size_t kBinaryVertexBytes = 12;  // three float32
constexpr std::size_t kBinaryFaceBytes = 4;     // the int32 vertex count at least

[[noreturn]] void fail(const std::string& problem) { throw InputError(problem); }

[[noreturn]] void failAt(Index line, const std::string& problem) {
  fail(fmt::format("line {}: {}", line, problem));
}

// The token as shown in a message: printable and short.
std::string shown(std::string_view token) {
  constexpr std::size_t kMaxShown = 24;
  std::string out;
  for (const char c : token.substr(0, kMaxShown)) {
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  if (token.size() > kMaxShown) out += "...";
  return out;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && isSpace(line[k])) ++k;
    const std::size_t start = k;
    while (k < line.size() && !isSpace(line[k])) ++k;
    if (k > start) out.push_back(line.substr(start, k - start));
  }
  return out;
}

// Lines of a text, numbered from 1, without their '\n'.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  // The next line with a token that is not a '#' comment; false at the end.
  // Without `comments`, a comment line is an error (OpenMesh's OFF reader
  // takes none: it reads no vertex after one and says nothing).
  bool nextContent(std::vector<std::string_view>& words, bool comments = true) {
    std::string_view line;
    while (next(line)) {
      words = tokens(line);
      if (words.empty()) continue;
      if (words.front().front() != '#') return true;
      if (!comments) fail(fmt::format("line {}: OpenMesh's OFF reader takes no comment lines", number_));
    }
    return false;
  }
  Index number() const { return number_; }
  std::size_t bytesLeft() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  Index number_ = 0;
};

// A decimal number as C++ streams read one: sign, digits with at most one
// point, optional exponent. Not hex, not nan or inf.
bool isDecimal(std::string_view s) {
  std::size_t k = 0;
  if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
  std::size_t digits = 0;
  while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k, ++digits;
  if (k < s.size() && s[k] == '.') {
    ++k;
    while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k, ++digits;
  }
  if (digits == 0) return false;
  if (k < s.size() && (s[k] == 'e' || s[k] == 'E')) {
    ++k;
    if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
    std::size_t exponentDigits = 0;
    while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k, ++exponentDigits;
    if (exponentDigits == 0) return false;
  }
  return k == s.size();
}

// OpenMesh reads ASCII coordinates as float: beyond FLT_MAX the stream fails
// and the vertex is skipped; underflow reads as zero, which is harmless.
void checkCoordinate(std::string_view token, Index line) {
  if (!isDecimal(token)) {
    failAt(line, fmt::format("coordinate '{}' is not a finite decimal number", shown(token)));
  }
  const double x = std::strtod(std::string(token).c_str(), nullptr);
  if (!(std::abs(x) <= FLT_MAX)) {
    failAt(line, fmt::format("coordinate '{}' is beyond the float range OpenMesh reads (|x| <= {:g})",
                             shown(token), FLT_MAX));
  }
}

// Values after the coordinates (w, colours, normals, up to a '#' comment)
// must be numbers too: a stream that fails on one reads nothing after it.
void checkNumbers(const std::vector<std::string_view>& words, std::size_t first, Index line) {
  for (std::size_t k = first; k < words.size() && words[k].front() != '#'; ++k) {
    if (!isDecimal(words[k])) {
      failAt(line, fmt::format("value '{}' is not a finite decimal number", shown(words[k])));
    }
  }
}

void checkVertexLine(const std::vector<std::string_view>& words, std::size_t first, Index line) {
  if (words.size() < first + 3) failAt(line, "a vertex needs three coordinates");
  for (std::size_t k = first; k < first + 3; ++k) checkCoordinate(words[k], line);
  checkNumbers(words, first + 3, line);
}

Index readCount(std::string_view token, Index line, const char* what) {
  long long n = 0;
  for (const char c : token) {
    if (!std::isdigit(static_cast<unsigned char>(c)) || n > kMaxCount) {
      failAt(line, fmt::format("the {} count '{}' is not a whole number up to {}", what,
                               shown(token), kMaxCount));
    }
    n = 10 * n + (c - '0');
  }
  if (token.empty() || n > kMaxCount) {
    failAt(line, fmt::format("the {} count '{}' is not a whole number up to {}", what,
                             shown(token), kMaxCount));
  }
  return static_cast<Index>(n);
}

void checkFits(Index vertices, std::size_t vertexBytes, Index faces, std::size_t faceBytes,
               std::size_t bytesLeft) {
  const double needed = static_cast<double>(vertices) * static_cast<double>(vertexBytes) +
                        static_cast<double>(faces) * static_cast<double>(faceBytes);
  // One byte of slack: the last line may lack its newline
  if (needed > static_cast<double>(bytesLeft) + 1.0) {
    fail(fmt::format("declares {} vertices and {} faces, more than its {} bytes can hold",
                     vertices, faces, bytesLeft));
  }
}

// An integer token's value; beyond long long, a value no mesh index reaches
// (the range checks refuse it).
long long indexValue(std::string_view s) {
  const bool negative = !s.empty() && s[0] == '-';
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  long long value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) value = std::numeric_limits<long long>::max();
  return negative ? -value : value;
}

bool isInteger(std::string_view s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(),
                                   [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

// An OBJ face corner: v, v/t, v//n or v/t/n, each a non-zero integer
// (negative: counted back from the last vertex). OpenMesh's reader aborts on
// a face without a vertex index (an assert(), found by fuzz/).
bool isObjCorner(std::string_view token) {
  std::size_t parts = 0;
  for (std::size_t start = 0;;) {
    const std::size_t slash = std::min(token.find('/', start), token.size());
    const std::string_view part = token.substr(start, slash - start);
    const bool vertex = parts == 0;
    if (vertex ? !(isInteger(part) && part.find_first_not_of("+-0") != std::string_view::npos)
               : !(part.empty() || isInteger(part))) {
      return false;
    }
    if (++parts > 3) return false;
    if (slash == token.size()) return true;
    start = slash + 1;
  }
}

DeclaredMeshCounts checkObj(std::string_view bytes) {
  DeclaredMeshCounts counts;
  counts.vertices = 0;
  Lines lines(bytes);
  std::vector<std::string_view> words;
  while (lines.nextContent(words)) {
    if (words.front() == "v") {
      checkVertexLine(words, 1, lines.number());
      ++*counts.vertices;
    } else if (words.front() == "f") {
      if (words.size() < 4) failAt(lines.number(), "a face needs at least three vertices");
      for (std::size_t k = 1; k < words.size(); ++k) {
        if (!isObjCorner(words[k])) {
          failAt(lines.number(), fmt::format("face corner '{}' is not v, v/t, v//n or v/t/n with "
                                             "non-zero integer indices",
                                             shown(words[k])));
        }
        // Out of range, OpenMesh drops the face; a face with repeated
        // vertices it drops too, and that one mesh_file.cpp counts as
        // degenerate, so the two must be told apart here
        const std::string_view part = words[k].substr(0, words[k].find('/'));
        const long long index = indexValue(part);
        if (index > 0 ? index > *counts.vertices : -index > *counts.vertices) {
          failAt(lines.number(), fmt::format("vertex index {} is out of range ({} vertices so far)",
                                             index, *counts.vertices));
        }
      }
      ++counts.faces;
    } else if (words.front() == "mtllib" && words.size() > 1) {
      // OpenMesh reads the rest of the line as one name, beside the OBJ file
      counts.materialFiles.emplace_back(words[1].data(), words.back().data() + words.back().size());
    }
  }
  return counts;
}

// Little-endian unsigned integer of `size` bytes at `at`.
std::uint64_t littleEndian(std::string_view bytes, std::size_t at, std::size_t size) {
  std::uint64_t value = 0;
  for (std::size_t k = size; k-- > 0;) {
    value = (value << 8) | static_cast<unsigned char>(bytes[at + k]);
  }
  return value;
}

// A binary OFF body: vertices of three float32, then faces as an int32
// vertex count and as many int32 indices; every count must leave room for
// what it announces (OpenMesh reads a face's count and pushes that many
// indices, past the end of the file if need be: a count of 1e9 takes
// minutes and gigabytes).
void walkBinaryOff(std::string_view bytes, std::size_t at, Index vertices, Index faces) {
  at += static_cast<std::size_t>(vertices) * kBinaryVertexBytes;
  for (Index f = 0; f < faces; ++f) {
    if (at + kBinaryFaceBytes > bytes.size()) {
      fail(fmt::format("binary OFF file ends after {} of its {} faces", f, faces));
    }
    const auto count = static_cast<std::int32_t>(littleEndian(bytes, at, kBinaryFaceBytes));
    at += kBinaryFaceBytes;
    if (count < 0 || static_cast<std::size_t>(count) > (bytes.size() - at) / kBinaryFaceBytes) {
      fail(fmt::format("binary OFF face {} has {} vertices, more than the file holds", f, count));
    }
    at += static_cast<std::size_t>(count) * kBinaryFaceBytes;
  }
}

DeclaredMeshCounts checkOff(std::string_view bytes) {
  Lines lines(bytes);
  std::vector<std::string_view> words;
  // Header: [ST][C][N][4][n]OFF, optionally BINARY, alone on the first line
  if (!lines.nextContent(words, false) || words.front().size() < 3 ||
      words.front().substr(words.front().size() - 3) != "OFF") {
    fail("an OFF file starts with the keyword OFF (or COFF, NOFF, STOFF, ...)");
  }
  const bool binary = words.size() == 2 && words[1] == "BINARY";
  if (words.size() > 1 && !binary) {
    failAt(lines.number(), "OpenMesh's OFF reader wants the counts on the line after the keyword");
  }
  if (binary) {
    // The layout of colours, normals and texture coordinates in binary OFF
    // is OpenMesh's own; only the plain layout is walked, so only it is read
    if (words[0] != "OFF") {
      failAt(lines.number(), fmt::format("binary OFF is read without colours, normals or "
                                         "texture coordinates ('OFF BINARY', not '{} BINARY')",
                                         shown(words[0])));
    }
    const std::size_t start = bytes.size() - lines.bytesLeft();
    if (lines.bytesLeft() < kOffBinaryCountBytes) fail("binary OFF file ends before its counts");
    const auto vertices = static_cast<std::int32_t>(littleEndian(bytes, start, 4));
    const auto faces = static_cast<std::int32_t>(littleEndian(bytes, start + 4, 4));
    if (vertices < 0 || faces < 0) {
      fail(fmt::format("binary OFF file declares negative counts ({} vertices, {} faces)", vertices,
                       faces));
    }
    checkFits(vertices, kBinaryVertexBytes, faces, kBinaryFaceBytes,
              lines.bytesLeft() - kOffBinaryCountBytes);
    walkBinaryOff(bytes, start + kOffBinaryCountBytes, vertices, faces);
    return DeclaredMeshCounts{.vertices = vertices, .faces = faces, .materialFiles = {}};
  }
  std::vector<std::string_view> counts;
  if (!lines.nextContent(counts, false)) fail("the OFF file ends before its vertex and face counts");
  if (counts.size() != 3) failAt(lines.number(), "expected the vertex, face and edge counts");
  const Index vertices = readCount(counts[0], lines.number(), "vertex");
  const Index faces = readCount(counts[1], lines.number(), "face");
  readCount(counts[2], lines.number(), "edge");
  checkFits(vertices, kMinAsciiVertexBytes, faces, kMinAsciiFaceBytes, lines.bytesLeft());
  for (Index v = 0; v < vertices; ++v) {
    if (!lines.nextContent(words, false)) {
      fail(fmt::format("the file ends after {} of its {} vertices", v, vertices));
    }
    checkVertexLine(words, 0, lines.number());
  }
  // A face on one line: its vertex count, then that many indices (colours may follow)
  for (Index f = 0; f < faces; ++f) {
    if (!lines.nextContent(words, false)) {
      fail(fmt::format("the file ends after {} of its {} faces", f, faces));
    }
    const Index count = readCount(words[0], lines.number(), "face vertex");
    if (static_cast<std::size_t>(count) >= words.size()) {
      failAt(lines.number(), fmt::format("a face of {} vertices needs {} indices on its line, got {}",
                                         count, count, words.size() - 1));
    }
    for (std::size_t k = 1; k <= static_cast<std::size_t>(count); ++k) {
      if (!isInteger(words[k])) {
        failAt(lines.number(), fmt::format("vertex index '{}' is not an integer", shown(words[k])));
      }
      // As for OBJ: told apart from the repeated vertices OpenMesh also drops
      const long long index = indexValue(words[k]);
      if (index < 0 || index >= vertices) {
        failAt(lines.number(), fmt::format("vertex index {} is out of range (the file has {} "
                                           "vertices)", index, vertices));
      }
    }
    checkNumbers(words, static_cast<std::size_t>(count) + 1, lines.number());
  }
  return DeclaredMeshCounts{.vertices = vertices, .faces = faces, .materialFiles = {}};
}

struct PlyProperty {
  std::string name;
  bool list = false;
  std::size_t countBytes = 0;  // list: bytes of its count (binary)
  std::size_t valueBytes = 0;  // the value, or each list item (binary)
  bool integerValues = false;  // of an integer type (not float or double)
};

struct PlyElement {
  std::string name;
  Index count = 0;
  std::vector<PlyProperty> properties;
};

std::size_t plyTypeBytes(std::string_view type, Index line) {
  for (const auto& [names, size] :
       {std::pair{"char int8 uchar uint8", 1}, std::pair{"short int16 ushort uint16", 2},
        std::pair{"int int32 uint uint32 float float32", 4}, std::pair{"double float64", 8}}) {
    for (const std::string_view name : tokens(names)) {
      if (name == type) return static_cast<std::size_t>(size);
    }
  }
  failAt(line, fmt::format("unknown PLY property type '{}'", shown(type)));
}

bool isPlyIntegerType(std::string_view type) {
  return type != "float" && type != "float32" && type != "double" && type != "float64";
}

// Every element of a binary PLY body, property by property: each list's
// count must leave room for its items (OpenMesh reads past the end).
void walkBinaryPly(std::string_view bytes, std::size_t at, const std::vector<PlyElement>& elements,
                   bool bigEndian) {
  for (const PlyElement& e : elements) {
    for (Index k = 0; k < e.count; ++k) {
      for (const PlyProperty& p : e.properties) {
        std::size_t items = 1;
        if (p.list) {
          if (at + p.countBytes > bytes.size()) {
            fail(fmt::format("binary PLY ends inside element '{}' {}", shown(e.name), k));
          }
          std::uint64_t count = 0;
          for (std::size_t b = 0; b < p.countBytes; ++b) {
            const std::size_t byte = bigEndian ? b : p.countBytes - 1 - b;
            count = (count << 8) | static_cast<unsigned char>(bytes[at + byte]);
          }
          at += p.countBytes;
          items = static_cast<std::size_t>(std::min<std::uint64_t>(count, bytes.size()));
        }
        if (items > (bytes.size() - at) / p.valueBytes) {
          fail(fmt::format("binary PLY ends inside element '{}' {} (property {})", shown(e.name), k,
                           shown(p.name)));
        }
        at += items * p.valueBytes;
      }
    }
  }
}

// One ASCII PLY element line, property by property (a list: its count, then
// as many values), each value a number of its type (a stream that fails to
// read one misaligns every value after it); a vertex's x, y and z must be
// finite floats.
void walkAsciiPlyLine(const std::vector<std::string_view>& words, const PlyElement& e, Index line) {
  const auto tooShort = [&](const PlyProperty& p) {
    failAt(line, fmt::format("element '{}' has too few values on its line (property {})",
                             shown(e.name), shown(p.name)));
  };
  std::size_t at = 0;  // invariant: at <= words.size()
  for (const PlyProperty& p : e.properties) {
    std::size_t items = 1;
    if (p.list) {
      if (at == words.size()) tooShort(p);
      items = static_cast<std::size_t>(readCount(words[at], line, "list"));
      ++at;
    }
    if (items > words.size() - at) tooShort(p);
    for (std::size_t k = at; k < at + items; ++k) {
      if (!(p.integerValues ? isInteger(words[k]) : isDecimal(words[k]))) {
        failAt(line, fmt::format("element '{}' property {}: '{}' is not {}", shown(e.name),
                                 shown(p.name), shown(words[k]),
                                 p.integerValues ? "an integer" : "a finite decimal number"));
      }
    }
    if (e.name == "vertex" && !p.list && (p.name == "x" || p.name == "y" || p.name == "z")) {
      checkCoordinate(words[at], line);
    }
    at += items;
  }
}

DeclaredMeshCounts checkPly(std::string_view bytes) {
  Lines lines(bytes);
  std::string_view line;
  if (!lines.next(line) || tokens(line) != std::vector<std::string_view>{"ply"}) {
    fail("a PLY file starts with the line 'ply'");
  }
  // The header, line by line: OpenMesh's reader loops forever or crashes on
  // lines it does not expect (mesh_file_check.hpp)
  std::string format;
  std::vector<PlyElement> elements;
  for (;;) {
    if (!lines.next(line)) fail("the PLY header has no 'end_header'");
    const std::vector<std::string_view> words = tokens(line);
    if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "end_header" && words.size() == 1) break;
    if (words[0] == "format" && words.size() == 3 && isDecimal(words[2]) && format.empty()) {
      format = std::string(words[1]);
    } else if (words[0] == "element" && words.size() == 3) {
      elements.push_back(PlyElement{std::string(words[1]),
                                    readCount(words[2], lines.number(), "element"), {}});
    } else if (words[0] == "property" && !elements.empty() && words.size() == 3) {
      elements.back().properties.push_back(PlyProperty{std::string(words[2]), false, 0,
                                                       plyTypeBytes(words[1], lines.number()),
                                                       isPlyIntegerType(words[1])});
    } else if (words[0] == "property" && !elements.empty() && words.size() == 5 &&
               words[1] == "list") {
      if (!isPlyIntegerType(words[2])) {
        failAt(lines.number(), fmt::format("a PLY list count is an integer type, not '{}'",
                                           shown(words[2])));
      }
      elements.back().properties.push_back(PlyProperty{std::string(words[4]), true,
                                                       plyTypeBytes(words[2], lines.number()),
                                                       plyTypeBytes(words[3], lines.number()),
                                                       isPlyIntegerType(words[3])});
    } else {
      failAt(lines.number(), fmt::format("unexpected PLY header line '{}'", shown(line)));
    }
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian" && format != "binary_big_endian") {
    fail(fmt::format("PLY format '{}' is not ascii, binary_little_endian or binary_big_endian",
                     shown(format)));
  }

  // Every element takes some bytes; what the counts need must fit
  DeclaredMeshCounts counts;
  double needed = 0.0;
  for (const PlyElement& e : elements) {
    if (e.properties.empty() && e.count > 0) {
      fail(fmt::format("PLY element '{}' has no properties", shown(e.name)));
    }
    std::size_t each = 0;
    for (const PlyProperty& p : e.properties) {
      each += ascii ? kMinAsciiPlyPropertyBytes : (p.list ? p.countBytes : p.valueBytes);
    }
    needed += static_cast<double>(e.count) * static_cast<double>(each);
    if (e.name == "vertex") counts.vertices = e.count;
    if (e.name == "face") counts.faces = e.count;
  }
  if (needed > static_cast<double>(lines.bytesLeft()) + 1.0) {
    fail(fmt::format("the PLY header declares more elements than the {} bytes after it can hold",
                     lines.bytesLeft()));
  }
  if (!counts.vertices) fail("the PLY file has no 'element vertex'");
  for (const PlyElement& e : elements) {
    if (e.name != "vertex") continue;
    for (const char* axis : {"x", "y", "z"}) {
      const auto has = [&](const PlyProperty& p) { return !p.list && p.name == axis; };
      if (std::none_of(e.properties.begin(), e.properties.end(), has)) {
        fail(fmt::format("PLY element 'vertex' has no property {}", axis));
      }
    }
  }

  // The body, element by element
  if (!ascii) {
    walkBinaryPly(bytes, bytes.size() - lines.bytesLeft(), elements,
                  format == "binary_big_endian");
    return counts;
  }
  for (const PlyElement& e : elements) {
    for (Index k = 0; k < e.count; ++k) {
      if (!lines.next(line)) {
        fail(fmt::format("the file ends after {} of its {} '{}' elements", k, e.count,
                         shown(e.name)));
      }
      walkAsciiPlyLine(tokens(line), e, lines.number());
    }
  }
  return counts;
}

DeclaredMeshCounts checkStl(std::string_view bytes) {
  DeclaredMeshCounts counts;
  if (bytes.size() >= kStlHeaderBytes) {
    std::uint32_t triangles = 0;
    std::memcpy(&triangles, bytes.data() + kStlCountOffset, sizeof triangles);  // little-endian
    if (kStlHeaderBytes + kStlTriangleBytes * std::size_t{triangles} == bytes.size()) {
      for (std::size_t t = 0; t < triangles; ++t) {
        for (std::size_t k = 0; k < 9; ++k) {
          float x = 0.0F;
          std::memcpy(&x,
                      bytes.data() + kStlHeaderBytes + kStlTriangleBytes * t +
                          kStlFirstVertexOffset + sizeof(float) * k,
                      sizeof x);
          if (!std::isfinite(x)) {
            fail(fmt::format("binary STL triangle {}: vertex {} is not finite", t, k / 3));
          }
        }
      }
      counts.faces = static_cast<Index>(triangles);
      return counts;
    }
  }
  Lines lines(bytes);
  std::vector<std::string_view> words;
  if (!lines.nextContent(words) || words.front() != "solid") {
    fail(fmt::format(
        "neither ASCII STL (starting with 'solid') nor binary STL (84 + 50 n bytes for n "
        "triangles; this file has {} bytes)",
        bytes.size()));
  }
  while (lines.nextContent(words)) {
    if (words.front() == "vertex") checkVertexLine(words, 1, lines.number());
    if (words.front() == "facet") ++counts.faces;
  }
  return counts;
}

}  // namespace

DeclaredMeshCounts checkMeshFileBytes(std::string_view bytes, std::string_view format) {
  if (format == "obj") return checkObj(bytes);
  if (format == "off") return checkOff(bytes);
  if (format == "ply") return checkPly(bytes);
  if (format == "stl") return checkStl(bytes);
  fail(fmt::format("unsupported mesh format '{}'", shown(format)));
}

}  // namespace radfmm
