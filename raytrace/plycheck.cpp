#include "raytrace/plycheck.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "util/filecheck.h"

namespace shl {

namespace {

// Scalar type sizes of the PLY grammar (both naming schemes); 0 = unknown.
int TypeSize(std::string_view t, bool& integer) {
  struct Entry {
    const char* name;
    int size;
    bool integer;
  };
  static const Entry kTypes[] = {{"char", 1, true},    {"uchar", 1, true},   {"int8", 1, true},
                                 {"uint8", 1, true},   {"short", 2, true},   {"ushort", 2, true},
                                 {"int16", 2, true},   {"uint16", 2, true},  {"int", 4, true},
                                 {"uint", 4, true},    {"int32", 4, true},   {"uint32", 4, true},
                                 {"float", 4, false},  {"float32", 4, false}, {"double", 8, false},
                                 {"float64", 8, false}};
  for (const Entry& e : kTypes)
    if (t == e.name) {
      integer = e.integer;
      return e.size;
    }
  return 0;
}

bool Signed(std::string_view t) { return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32"; }

struct Property {
  bool list = false;
  std::string countType, valueType;
  int countSize = 0, valueSize = 0;
  std::string name;
};
struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

constexpr uint64_t kMaxPolygon = 65535;

// Reads a binary integer of a PLY type at p (little or big endian).
int64_t ReadInt(const unsigned char* p, int size, bool isSigned, bool big) {
  uint64_t u = 0;
  for (int k = 0; k < size; ++k) u |= uint64_t(p[big ? size - 1 - k : k]) << (8 * k);
  if (isSigned && size < 8 && (u >> (8 * size - 1)) & 1) u |= ~uint64_t(0) << (8 * size);
  return int64_t(u);
}

}  // namespace

Status CheckPly(std::string_view bytes, const std::string& path) {
  // --- header ---
  size_t pos = 0;
  int lineNo = 0;
  auto nextLine = [&](std::string_view& line) {
    if (pos >= bytes.size()) return false;
    size_t e = bytes.find('\n', pos);
    if (e == std::string_view::npos) e = bytes.size();
    line = bytes.substr(pos, e - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = std::min(bytes.size(), e + 1);
    ++lineNo;
    return true;
  };
  // The header is text: a NUL or other control byte ends a line early for
  // Assimp's parser while ours reads on, and the two would disagree about
  // the layout of the body.
  auto controlByte = [](std::string_view l) -> int {
    for (const char c : l) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && u != '\t') || u == 0x7f) return u;
    }
    return -1;
  };
  auto err = [&](const std::string& what) { return MakeError(path + ": line " + std::to_string(lineNo) + ": " + what); };
  std::string_view line;
  if (!nextLine(line) || line != "ply") return MakeError(path + ": not a PLY file (no 'ply' magic line)");
  if (!nextLine(line)) return err("missing format line");
  if (const int c = controlByte(line); c >= 0)
    return err("control byte " + PrintableText(std::string(1, char(c))) + " in the header");
  std::vector<std::string_view> t = Split(line);
  if (t.size() != 3 || t[0] != "format" || t[2] != "1.0") return err("expected 'format <ascii|binary_*> 1.0'");
  const bool ascii = t[1] == "ascii", big = t[1] == "binary_big_endian";
  if (!ascii && !big && t[1] != "binary_little_endian") return err("unknown format '" + PrintableText(t[1]) + "'");
  std::vector<Element> elements;
  for (;;) {
    if (!nextLine(line)) return err("missing end_header");
    if (lineNo > 10000) return err("header too long");
    if (const int c = controlByte(line); c >= 0)
      return err("control byte " + PrintableText(std::string(1, char(c))) + " in the header");
    t = Split(line);
    if (t.empty()) return err("empty header line");
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      if (t.size() != 1) return err("junk after end_header");
      break;
    }
    if (t[0] == "element") {
      if (t.size() != 3) return err("expected 'element <name> <count>'");
      Element e;
      e.name = PrintableText(t[1]);
      auto [p, ec] = std::from_chars(t[2].data(), t[2].data() + t[2].size(), e.count);
      if (ec != std::errc() || p != t[2].data() + t[2].size()) return err("bad element count '" + PrintableText(t[2]) + "'");
      // Every item takes at least one byte (or one token): a count beyond
      // the file size is a lie that would make importers allocate for it.
      if (e.count > bytes.size()) return err("element '" + e.name + "' claims more items than the file has bytes");
      for (const Element& o : elements)
        if (o.name == e.name) return err("element '" + e.name + "' defined twice");
      elements.push_back(std::move(e));
      continue;
    }
    if (t[0] == "property") {
      if (elements.empty()) return err("property before any element");
      Property p;
      bool integer = false;
      if (t.size() == 5 && t[1] == "list") {
        p.list = true;
        p.countType = PrintableText(t[2]);
        p.valueType = PrintableText(t[3]);
        p.countSize = TypeSize(t[2], integer);
        if (!p.countSize || !integer) return err("list count type '" + p.countType + "' is not an integer type");
        p.valueSize = TypeSize(t[3], integer);
        p.name = PrintableText(t[4]);
      } else if (t.size() == 3) {
        p.valueType = PrintableText(t[1]);
        p.valueSize = TypeSize(t[1], integer);
        p.name = PrintableText(t[2]);
      } else {
        return err("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      if (!p.valueSize) return err("unknown property type '" + p.valueType + "'");
      for (const Property& o : elements.back().properties)
        if (o.name == p.name) return err("property '" + p.name + "' defined twice");
      elements.back().properties.push_back(std::move(p));
      continue;
    }
    return err("unknown header keyword '" + PrintableText(t[0]) + "'");
  }

  // What a triangle mesh needs: vertex x, y, z scalars and a face index list.
  const Element* vertex = nullptr;
  const Element* face = nullptr;
  for (const Element& e : elements) {
    if (e.properties.empty() && e.count > 0) return MakeError(path + ": element '" + e.name + "' has no properties");
    if (e.name == "vertex") vertex = &e;
    if (e.name == "face") face = &e;
  }
  if (!vertex) return MakeError(path + ": no vertex element");
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (const Property& p : vertex->properties) found |= p.name == axis && !p.list;
    if (!found) return MakeError(path + ": vertex element has no scalar property '" + axis + "'");
  }
  if (!face) return MakeError(path + ": no face element");
  // Assimp leaks the mesh it builds for a file without faces: refuse first.
  if (face->count == 0) return MakeError(path + ": no triangles (the face element is empty)");
  int indexList = -1;
  for (size_t k = 0; k < face->properties.size(); ++k) {
    const Property& p = face->properties[k];
    if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) indexList = int(k);
  }
  if (indexList < 0) return MakeError(path + ": face element has no vertex_indices list");
  {
    bool integer = false;
    TypeSize(face->properties[size_t(indexList)].valueType, integer);
    if (!integer) return MakeError(path + ": vertex_indices are not integers");
  }
  const uint64_t nv = vertex->count;

  // --- body ---
  const std::string_view body = bytes.substr(pos);
  if (ascii) {
    size_t q = 0;
    uint64_t tokenNo = 0;
    // Assimp reads the body line by line, one item a line, and goes wrong
    // (up to a crash) on an empty line between items or an item split over
    // lines: such bodies are refused. A NUL is a byte of a token, not a
    // separator. newLine says whether a line ended before the token.
    bool newLine = false, blankLine = false;
    auto token = [&](std::string_view& tok) {
      bool lineEmpty = q == 0;  // the body starts a line
      newLine = q == 0;
      blankLine = false;
      while (q < body.size() && body[q] && std::strchr(" \t\r\n", body[q])) {
        if (body[q] == '\n') {
          if (lineEmpty) blankLine = true;
          lineEmpty = newLine = true;
        }
        ++q;
      }
      const size_t b = q;
      while (q < body.size() && (!body[q] || !std::strchr(" \t\r\n", body[q]))) ++q;
      tok = body.substr(b, q - b);
      ++tokenNo;
      return !tok.empty();
    };
    for (const Element& e : elements)
      for (uint64_t i = 0; i < e.count; ++i) {
        auto itemErr = [&](const std::string& what) {
          return MakeError(path + ": element '" + e.name + "' item " + std::to_string(i) + ": " + what);
        };
        bool firstToken = true;
        // The next token of this item, on the item's own line.
        auto next = [&](std::string_view& tok) -> Status {
          if (!token(tok)) return itemErr("file ends early");
          if (blankLine) return itemErr("an empty line comes before it");
          if (firstToken && !newLine) return itemErr("does not start a line (one item a line)");
          if (!firstToken && newLine) return itemErr("is split over lines (one item a line)");
          firstToken = false;
          return {};
        };
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          std::string_view tok;
          uint64_t n = 1;
          if (p.list) {
            if (Status st = next(tok); !st) return st;
            int64_t c = 0;
            auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), c);
            if (ec != std::errc() || ptr != tok.data() + tok.size() || c < 0 || uint64_t(c) > kMaxPolygon)
              return itemErr("bad list count '" + PrintableText(tok) + "'");
            n = uint64_t(c);
            if (&e == face && int(k) == indexList && n < 3) return itemErr("a face needs at least 3 vertices");
          }
          for (uint64_t j = 0; j < n; ++j) {
            if (Status st = next(tok); !st) return st;
            double v = 0;
            auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
            // nan/inf parse; they are rejected later as non-finite vertices.
            if (ec != std::errc() || ptr != tok.data() + tok.size())
              return itemErr("'" + PrintableText(tok) + "' is not a number");
            if (&e == face && int(k) == indexList && !(v >= 0 && v < double(nv) && v == std::floor(v)))
              return itemErr("vertex index '" + PrintableText(tok) + "' is out of range (" + std::to_string(nv) +
                             " vertices)");
          }
        }
      }
    // Whitespace may follow the last item, nothing else (Assimp reads on).
    if (std::string_view extra; token(extra))
      return MakeError(path + ": token " + std::to_string(tokenNo) + " ('" + PrintableText(extra.substr(0, 32)) +
                       "') follows the last element");
    return {};
  }
  const auto* data = reinterpret_cast<const unsigned char*>(body.data());
  uint64_t q = 0;
  for (const Element& e : elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        auto byteErr = [&](const std::string& what, uint64_t extra = 0) {
          return MakeError(path + ": byte " + std::to_string(pos + q + extra) + ": element '" + e.name + "' item " +
                           std::to_string(i) + ": " + what);
        };
        uint64_t n = 1;
        if (p.list) {
          if (q + uint64_t(p.countSize) > body.size()) return byteErr("file ends early");
          const int64_t c = ReadInt(data + q, p.countSize, Signed(p.countType), big);
          q += uint64_t(p.countSize);
          if (c < 0 || uint64_t(c) > kMaxPolygon) return byteErr("bad list count " + std::to_string(c));
          n = uint64_t(c);
          if (&e == face && int(k) == indexList && n < 3) return byteErr("a face needs at least 3 vertices");
        }
        if (q + n * uint64_t(p.valueSize) > body.size()) return byteErr("file ends early");
        if (&e == face && int(k) == indexList)
          for (uint64_t j = 0; j < n; ++j) {
            const int64_t v = ReadInt(data + q + j * uint64_t(p.valueSize), p.valueSize, Signed(p.valueType), big);
            if (v < 0 || uint64_t(v) >= nv)
              return byteErr("vertex index " + std::to_string(v) + " is out of range (" + std::to_string(nv) +
                                 " vertices)",
                             j * uint64_t(p.valueSize));
          }
        q += n * uint64_t(p.valueSize);
      }
  return {};
}

}  // namespace shl
