// Sequence metafile header parsing (see sequence_header.hpp; format notes in FORMATS.md).
// Method: one pass over '\n'-terminated lines, split at the first '=', keys compared
// case-insensitively, as IGSIO's vtkIGSIOMetaImageSequenceIO reads them.
#include "acquire/sequence_header.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace contessa::acquire {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool istartsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::size_t j = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i > j) out.push_back(s.substr(j, i - j));
  }
  return out;
}

bool parseDouble(std::string_view w, double& out) {
  // strtod needs a terminated string; words are short.
  const std::string tmp(w);
  char* end = nullptr;
  out = std::strtod(tmp.c_str(), &end);
  return end == tmp.c_str() + tmp.size() && !tmp.empty() && std::isfinite(out);
}

bool parseUnsigned(std::string_view w, std::uint64_t& out) {
  const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
  return r.ec == std::errc{} && r.ptr == w.data() + w.size();
}

std::string lineRef(std::string_view name, std::size_t line) {
  return std::string(name) + ":" + std::to_string(line);
}

}  // namespace

const HeaderLine* SequenceHeader::find(std::string_view key) const {
  for (auto it = globals.rbegin(); it != globals.rend(); ++it) {
    if (iequals(it->key, key)) return &*it;
  }
  return nullptr;
}

const HeaderLine* SequenceHeader::frameField(std::uint64_t index,
                                             std::string_view fieldName) const {
  const auto it = frameFields.find(index);
  if (it == frameFields.end()) return nullptr;
  for (auto f = it->second.rbegin(); f != it->second.rend(); ++f) {
    if (iequals(f->key, fieldName)) return &*f;
  }
  return nullptr;
}

Expected<SequenceHeader> parseSequenceHeader(std::string_view bytes, std::string_view name) {
  SequenceHeader h;
  std::size_t pos = 0, lineNo = 0;
  bool sawObjectType = false, done = false;
  std::vector<std::string> seenKeys;
  while (pos < bytes.size() && !done) {
    const std::size_t nl = bytes.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    const std::string_view raw = bytes.substr(pos, end - pos);
    ++lineNo;
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    const std::size_t eq = raw.find('=');
    if (eq == std::string_view::npos) {
      if (!trim(raw).empty()) {
        h.warnings.push_back(lineRef(name, lineNo) + ": line without '=' skipped");
      }
      continue;
    }
    HeaderLine line{std::string(trim(raw.substr(0, eq))), std::string(trim(raw.substr(eq + 1))),
                    lineNo};
    if (lineNo == 1 && !iequals(line.key, "ObjectType")) {
      return fail(
          ErrorCode::BadInput,
          lineRef(name, 1) +
              ": not a sequence metafile (the first line must be 'ObjectType = Image', found '" +
              std::string(trim(raw.substr(0, 60))) + "')");
    }
    if (iequals(line.key, "ObjectType")) sawObjectType = true;
    if (istartsWith(line.key, "Seq_Frame")) {
      const std::string_view rest = std::string_view(line.key).substr(9);
      const std::size_t us = rest.find('_');
      std::uint64_t index = 0;
      if (us == std::string_view::npos || us == 0 || !parseUnsigned(rest.substr(0, us), index) ||
          us + 1 >= rest.size()) {
        return fail(ErrorCode::BadInput,
                    lineRef(name, lineNo) + ": per-frame key '" + line.key +
                        "' has no frame index and field (Seq_FrameNNNN_Field)");
      }
      line.key = std::string(rest.substr(us + 1));
      h.frameFields[index].push_back(std::move(line));
      continue;
    }
    if (iequals(line.key, "ElementDataFile")) done = true;
    std::string lower = line.key;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (std::find(seenKeys.begin(), seenKeys.end(), lower) != seenKeys.end()) {
      h.warnings.push_back(lineRef(name, lineNo) + ": key '" + line.key +
                           "' repeats; the last value is used");
    } else {
      seenKeys.push_back(lower);
    }
    h.globals.push_back(std::move(line));
  }
  if (!sawObjectType) {
    return fail(ErrorCode::BadInput,
                std::string(name) + ": not a sequence metafile (no ObjectType line)");
  }
  if (!done) {
    return fail(ErrorCode::BadInput,
                std::string(name) +
                    ": header has no ElementDataFile line (the file is cut off; a recording " +
                    "interrupted by a crash is finished with 'contessa recover " +
                    std::string(name) + "')");
  }
  h.headerBytes = pos;
  return h;
}

Expected<SequenceLayout> layoutOf(const SequenceHeader& h, std::string_view name) {
  SequenceLayout L;
  auto where = [&](const HeaderLine* l) { return lineRef(name, l ? l->line : 0); };
  if (const HeaderLine* nd = h.find("NDims")) {
    if (trim(nd->value) != "3") {
      return fail(ErrorCode::Unsupported,
                  where(nd) + ": NDims = " + nd->value +
                      " is not supported (only 3: a sequence of 2D frames)");
    }
  } else {
    return fail(ErrorCode::BadInput, std::string(name) + ": no NDims line");
  }
  if (const HeaderLine* c = h.find("ElementNumberOfChannels")) {
    std::uint64_t ch = 0;
    if (!parseUnsigned(trim(c->value), ch) || (ch != 1 && ch != 3)) {
      return fail(ErrorCode::Unsupported,
                  where(c) + ": ElementNumberOfChannels = " + c->value + " (only 1 or 3)");
    }
    L.channels = static_cast<int>(ch);
  }
  const HeaderLine* dim = h.find("DimSize");
  if (dim == nullptr) return fail(ErrorCode::BadInput, std::string(name) + ": no DimSize line");
  std::vector<std::uint64_t> d;
  for (std::string_view w : words(dim->value)) {
    std::uint64_t v = 0;
    if (!parseUnsigned(w, v))
      return fail(ErrorCode::BadInput,
                  where(dim) + ": DimSize '" + dim->value + "' is not a list of whole numbers");
    d.push_back(v);
  }
  if (d.size() == 4) d.erase(d.begin());  // "C W H N" with several components
  if (d.size() != 3)
    return fail(ErrorCode::BadInput,
                where(dim) + ": DimSize needs W H N, found '" + dim->value + "'");
  if (d[0] == 0 || d[1] == 0 || d[0] > 16384 || d[1] > 16384) {
    return fail(ErrorCode::BadInput, where(dim) + ": frame size " + std::to_string(d[0]) + "x" +
                                         std::to_string(d[1]) + " out of range (1..16384)");
  }
  L.width = static_cast<int>(d[0]);
  L.height = static_cast<int>(d[1]);
  L.frames = d[2];
  const HeaderLine* et = h.find("ElementType");
  if (et == nullptr) return fail(ErrorCode::BadInput, std::string(name) + ": no ElementType line");
  struct T {
    const char* n;
    ElementType t;
    int b;
  };
  static constexpr T kTypes[] = {
      {"MET_UCHAR", ElementType::UChar, 1},   {"MET_CHAR", ElementType::Char, 1},
      {"MET_USHORT", ElementType::UShort, 2}, {"MET_SHORT", ElementType::Short, 2},
      {"MET_UINT", ElementType::UInt, 4},     {"MET_INT", ElementType::Int, 4},
      {"MET_FLOAT", ElementType::Float, 4},   {"MET_DOUBLE", ElementType::Double, 8}};
  bool known = false;
  for (const T& t : kTypes) {
    if (iequals(trim(et->value), t.n)) {
      L.elementType = t.t;
      L.bytesPerElement = t.b;
      known = true;
    }
  }
  if (!known) {
    return fail(ErrorCode::BadInput, where(et) + ": unknown ElementType '" + et->value +
                                         "' (MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, MET_UINT, "
                                         "MET_INT, MET_FLOAT, MET_DOUBLE)");
  }
  auto isTrue = [&](const char* key, bool& out) -> Expected<void> {
    if (const HeaderLine* l = h.find(key)) {
      if (iequals(l->value, "True") || l->value == "1") {
        out = true;
      } else if (iequals(l->value, "False") || l->value == "0") {
        out = false;
      } else {
        return fail(ErrorCode::BadInput,
                    where(l) + ": " + key + " must be True or False, found '" + l->value + "'");
      }
    }
    return {};
  };
  if (auto r = isTrue("BinaryDataByteOrderMSB", L.isBigEndian); !r)
    return std::unexpected(r.error());
  if (auto r = isTrue("ElementByteOrderMSB", L.isBigEndian); !r) return std::unexpected(r.error());
  if (auto r = isTrue("CompressedData", L.isCompressed); !r) return std::unexpected(r.error());
  if (const HeaderLine* cs = h.find("CompressedDataSize"); cs != nullptr && L.isCompressed) {
    std::uint64_t v = 0;
    if (!parseUnsigned(trim(cs->value), v))
      return fail(ErrorCode::BadInput,
                  where(cs) + ": CompressedDataSize '" + cs->value + "' is not a whole number");
    L.compressedBytes = v;
  }
  if (const HeaderLine* sp = h.find("ElementSpacing")) {
    const auto w = words(sp->value);
    for (std::size_t i = 0; i < w.size() && i < 3; ++i) {
      if (!parseDouble(w[i], L.spacingMm[i]) || !(L.spacingMm[i] > 0.0)) {
        return fail(ErrorCode::BadInput,
                    where(sp) + ": ElementSpacing '" + sp->value + "' must be positive numbers");
      }
    }
  }
  if (const HeaderLine* dt = h.find("DefaultFrameTransformName"))
    L.defaultTransformName = dt->value;
  const HeaderLine* df = h.find("ElementDataFile");
  if (iequals(df->value, "LOCAL")) {
    L.isLocal = true;
  } else if (istartsWith(df->value, "LIST") || df->value.find('%') != std::string::npos ||
             words(df->value).size() != 1) {
    return fail(ErrorCode::Unsupported, where(df) + ": ElementDataFile '" + df->value +
                                            "' (file lists and patterns are not supported)");
  } else if (df->value.find('/') != std::string::npos || df->value == "..") {
    return fail(ErrorCode::BadInput, where(df) + ": ElementDataFile '" + df->value +
                                         "' must name a file in the header's folder");
  } else {
    L.isLocal = false;
    L.dataFile = df->value;
  }
  if (L.frames > (std::uint64_t{1} << 40) / std::max<std::uint64_t>(L.frameBytes(), 1)) {
    return fail(ErrorCode::BadInput, where(dim) + ": " + std::to_string(L.frames) + " frames of " +
                                         std::to_string(L.frameBytes()) + " bytes exceed 1 TiB");
  }
  return L;
}

std::optional<double> parseNumber(std::string_view text) {
  double v = 0.0;
  if (!parseDouble(text, v)) return std::nullopt;
  return v;
}

std::optional<Mat4> parseMatrix16(std::string_view text) {
  const auto w = words(text);
  if (w.size() != 16) return std::nullopt;
  Mat4 m;
  for (std::size_t i = 0; i < 16; ++i) {
    if (!parseDouble(w[i], m.m[i])) return std::nullopt;
  }
  return m;
}

}  // namespace contessa::acquire
