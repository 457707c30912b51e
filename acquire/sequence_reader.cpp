// Sequence file reading (see sequence_reader.hpp; format in FORMATS.md). Frames are read in
// order with one frame of buffer; compressed data is inflated as a stream (IGSIO inflates the
// whole payload at once, which needs the whole recording in memory).
#include "acquire/sequence_reader.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

namespace contessa::acquire {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

constexpr std::size_t kHeaderLimit = 64u << 20;  // no real header comes near this
constexpr std::size_t kInflateChunk = 256u << 10;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool isInvalid(const HeaderLine* l) {
  return l != nullptr && lower(l->value).rfind("invalid", 0) == 0;
}

Expected<std::uint64_t> fileSize(std::FILE* f, const std::string& path) {
  if (std::fseek(f, 0, SEEK_END) != 0)
    return fail(ErrorCode::Io, path + ": cannot seek: " + std::strerror(errno));
  const long n = std::ftell(f);
  if (n < 0) return fail(ErrorCode::Io, path + ": cannot tell size: " + std::strerror(errno));
  return static_cast<std::uint64_t>(n);
}

}  // namespace

struct SequenceReader::State {
  std::string path, dataPath;
  SequenceReadOptions options;
  SequenceHeader header;
  SequenceLayout layout;
  FilePtr data;
  std::uint64_t dataStart = 0, dataAvailable = 0, nextIndex = 0;
  std::vector<std::string> warnings;
  std::vector<std::uint8_t> raw;  // one frame as stored
  // compressed
  z_stream zs{};
  bool zOpen = false, zEnded = false, checkedEnd = false;
  std::vector<std::uint8_t> zIn;
  std::uint64_t zConsumed = 0, zLimit = 0;
  // conversion of wide types, fixed by the first frame
  bool haveWindow = false;
  double lo = 0.0, hi = 1.0;

  ~State() {
    if (zOpen) inflateEnd(&zs);
  }

  std::string frameRef(std::uint64_t i) const {
    return path + ": frame " + std::to_string(i) + " of " + std::to_string(layout.frames);
  }

  Expected<void> readRaw(std::uint64_t i) {
    const std::uint64_t need = layout.frameBytes();
    raw.resize(need);
    if (!layout.isCompressed) {
      const std::size_t got = std::fread(raw.data(), 1, need, data.get());
      if (got != need) {
        const std::uint64_t at = dataStart + i * need + got;
        return fail(ErrorCode::BadInput, frameRef(i) + " is cut off: " + dataPath +
                                             " ends at byte offset " + std::to_string(at) +
                                             ", the frame needs bytes " +
                                             std::to_string(dataStart + i * need) + " to " +
                                             std::to_string(dataStart + (i + 1) * need - 1));
      }
      return {};
    }
    zs.next_out = raw.data();
    zs.avail_out = static_cast<uInt>(need);
    while (zs.avail_out > 0) {
      if (zEnded) {
        return fail(ErrorCode::BadInput,
                    frameRef(i) + ": the zlib stream ends inside this frame (" +
                        std::to_string(need - zs.avail_out) + " of " + std::to_string(need) +
                        " bytes inflated); the header's DimSize promises more frames");
      }
      if (zs.avail_in == 0) {
        const std::uint64_t left = zLimit - zConsumed;
        if (left == 0) {
          return fail(ErrorCode::BadInput,
                      frameRef(i) + ": compressed data cut off at byte offset " +
                          std::to_string(dataStart + zConsumed) + " of " + dataPath + " (" +
                          std::to_string(need - zs.avail_out) + " of " + std::to_string(need) +
                          " bytes of the frame inflated)");
        }
        const std::size_t want =
            static_cast<std::size_t>(std::min<std::uint64_t>(left, zIn.size()));
        const std::size_t got = std::fread(zIn.data(), 1, want, data.get());
        if (got == 0) {
          return fail(ErrorCode::BadInput,
                      frameRef(i) + ": compressed data cut off at byte offset " +
                          std::to_string(dataStart + zConsumed) + " of " + dataPath);
        }
        zConsumed += got;
        zs.next_in = zIn.data();
        zs.avail_in = static_cast<uInt>(got);
      }
      const int rc = inflate(&zs, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) {
        zEnded = true;
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        return fail(ErrorCode::BadInput,
                    frameRef(i) +
                        ": the zlib stream does not inflate near compressed byte offset " +
                        std::to_string(dataStart + zConsumed - zs.avail_in) + " (" +
                        (zs.msg ? zs.msg : "zlib error " + std::to_string(rc)) + ")");
      }
    }
    return {};
  }

  // After the last frame: the stream must end here, and its Adler-32 check (verified by
  // zlib at the stream's end) must hold; only then is damage inside the stream ruled out.
  Expected<void> finishStream() {
    std::uint8_t scratch[4096];
    for (;;) {
      if (zs.avail_in == 0) {
        const std::uint64_t left = zLimit - zConsumed;
        const std::size_t want =
            static_cast<std::size_t>(std::min<std::uint64_t>(left, zIn.size()));
        const std::size_t got = want > 0 ? std::fread(zIn.data(), 1, want, data.get()) : 0;
        if (got == 0) {
          return fail(
              ErrorCode::BadInput,
              path + ": the zlib stream has no end after the last frame (cut off at byte offset " +
                  std::to_string(dataStart + zConsumed) + ")");
        }
        zConsumed += got;
        zs.next_in = zIn.data();
        zs.avail_in = static_cast<uInt>(got);
      }
      zs.next_out = scratch;
      zs.avail_out = sizeof scratch;
      const int rc = inflate(&zs, Z_NO_FLUSH);
      if (zs.avail_out != sizeof scratch) {
        return fail(
            ErrorCode::BadInput,
            path + ": the zlib stream does not end after DimSize's " +
                std::to_string(layout.frames) +
                " frames: the frame count disagrees with the data, or the stream is damaged");
      }
      if (rc == Z_STREAM_END) return {};
      if (rc != Z_OK && rc != Z_BUF_ERROR) {
        return fail(ErrorCode::BadInput, path + ": the zlib stream is damaged (" +
                                             (zs.msg ? zs.msg : "zlib error") +
                                             " at its end): some frame of the " +
                                             std::to_string(layout.frames) + " holds wrong pixels");
      }
    }
  }

  double sample(std::size_t k) const {
    const std::uint8_t* p = raw.data() + k * static_cast<std::size_t>(layout.bytesPerElement);
    std::uint8_t b[8] = {};
    const auto n = static_cast<std::size_t>(layout.bytesPerElement);
    for (std::size_t j = 0; j < n; ++j) b[j] = layout.isBigEndian ? p[n - 1 - j] : p[j];
    switch (layout.elementType) {
      case ElementType::UChar:
        return b[0];
      case ElementType::Char:
        return static_cast<std::int8_t>(b[0]);
      case ElementType::UShort: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case ElementType::Short: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case ElementType::UInt: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case ElementType::Int: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case ElementType::Float: {
        float v;
        std::memcpy(&v, b, 4);
        return std::isfinite(v) ? v : 0.0;
      }
      case ElementType::Double: {
        double v;
        std::memcpy(&v, b, 8);
        return std::isfinite(v) ? v : 0.0;
      }
    }
    return 0.0;
  }

  void convert(Frame& out) {
    const std::size_t n =
        static_cast<std::size_t>(layout.width) * static_cast<std::size_t>(layout.height);
    out.width = layout.width;
    out.height = layout.height;
    out.strideBytes = layout.width;
    out.pixels.resize(n);
    const auto ch = static_cast<std::size_t>(layout.channels);
    if (layout.elementType == ElementType::UChar && ch == 1) {
      std::memcpy(out.pixels.data(), raw.data(), n);
      return;
    }
    auto value = [&](std::size_t px) {
      if (ch == 1) return sample(px);
      return 0.299 * sample(3 * px) + 0.587 * sample(3 * px + 1) + 0.114 * sample(3 * px + 2);
    };
    const bool narrow =
        layout.elementType == ElementType::UChar || layout.elementType == ElementType::Char;
    if (!narrow && !haveWindow) {
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (std::size_t px = 0; px < n; ++px) {
        const double v = value(px);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (!(hi > lo)) hi = lo + 1.0;
      haveWindow = true;
      warnings.push_back(path + ": element type wider than 8 bits mapped linearly from [" +
                         std::to_string(lo) + ", " + std::to_string(hi) +
                         "] (the first frame's range) to [0, 255]");
    }
    for (std::size_t px = 0; px < n; ++px) {
      double v = value(px);
      if (layout.elementType == ElementType::Char) {
        v += 128.0;
      } else if (!narrow) {
        v = (v - lo) * 255.0 / (hi - lo);
      }
      out.pixels[px] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }

  Expected<void> readMeta(std::uint64_t i, Frame& out) {
    out.index = i;
    out.hasTimestamp = false;
    out.timestampNs = 0;
    if (const HeaderLine* ts = header.frameField(i, "Timestamp")) {
      const std::optional<double> s = parseNumber(ts->value);
      if (!s || std::abs(*s) > 9.2e9) {
        return fail(ErrorCode::BadInput, path + ":" + std::to_string(ts->line) + ": frame " +
                                             std::to_string(i) + " Timestamp '" + ts->value +
                                             "' is not a number of seconds");
      }
      out.timestampNs = std::llround(*s * 1e9);
      out.hasTimestamp = true;
    }
    const HeaderLine* st = header.frameField(i, "ImageStatus");
    if (st == nullptr) st = header.frameField(i, "Status");
    out.isValid = !isInvalid(st);
    out.hasPose = false;
    out.pose = Mat4::identity();
    const std::string& name =
        options.transformName.empty() ? layout.defaultTransformName : options.transformName;
    if (name.empty()) return {};
    const HeaderLine* tf = header.frameField(i, name);
    if (tf == nullptr || isInvalid(header.frameField(i, name + "Status"))) return {};
    const auto m = parseMatrix16(tf->value);
    if (!m) {
      return fail(ErrorCode::BadInput, path + ":" + std::to_string(tf->line) + ": frame " +
                                           std::to_string(i) + " " + name +
                                           " is not 16 numbers: '" + tf->value.substr(0, 80) + "'");
    }
    out.pose = *m * Mat4::scale(layout.spacingMm[0], layout.spacingMm[1], 1.0);
    out.hasPose = true;
    return {};
  }
};

SequenceReader::SequenceReader(std::unique_ptr<State> state) : state_(std::move(state)) {}
SequenceReader::SequenceReader(SequenceReader&&) noexcept = default;
SequenceReader& SequenceReader::operator=(SequenceReader&&) noexcept = default;
SequenceReader::~SequenceReader() = default;

Expected<SequenceReader> SequenceReader::open(const std::string& path,
                                              const SequenceReadOptions& options) {
  auto s = std::make_unique<State>();
  s->path = path;
  s->options = options;
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) return fail(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  auto size = fileSize(f.get(), path);
  if (!size) return std::unexpected(size.error());
  std::rewind(f.get());
  // Read until the header parses (it ends at the ElementDataFile line).
  std::string buf;
  Expected<SequenceHeader> header = fail(ErrorCode::BadInput, path + ": empty file");
  while (buf.size() < std::min<std::uint64_t>(*size, kHeaderLimit)) {
    const std::size_t old = buf.size();
    buf.resize(std::min<std::size_t>(
        std::max<std::size_t>(2 * old, 1u << 16),
        static_cast<std::size_t>(std::min<std::uint64_t>(*size, kHeaderLimit))));
    const std::size_t got = std::fread(buf.data() + old, 1, buf.size() - old, f.get());
    buf.resize(old + got);
    if (got == 0) break;
    header = parseSequenceHeader(buf, path);
    if (header) break;
    if (header.error().message.find("ElementDataFile") == std::string::npos) break;
  }
  if (!header) return std::unexpected(header.error());
  s->header = std::move(*header);
  auto layout = layoutOf(s->header, path);
  if (!layout) return std::unexpected(layout.error());
  s->layout = *layout;
  s->warnings = s->header.warnings;
  for (std::uint64_t i = 0; i < s->layout.frames; ++i) {
    if (!s->header.frameFields.contains(i)) {
      s->warnings.push_back(path + ": frame " + std::to_string(i) +
                            " has no fields in the header (no timestamp, no pose)");
    }
  }
  for (const auto& [index, fields] : s->header.frameFields) {
    if (index >= s->layout.frames) {
      s->warnings.push_back(path + ": fields of frame " + std::to_string(index) +
                            " beyond DimSize's " + std::to_string(s->layout.frames) +
                            " frames are ignored");
      break;
    }
  }
  if (s->layout.isLocal) {
    s->data = std::move(f);
    s->dataPath = path;
    s->dataStart = s->header.headerBytes;
    s->dataAvailable = *size - s->dataStart;
  } else {
    s->dataPath = (std::filesystem::path(path).parent_path() / s->layout.dataFile).string();
    s->data.reset(std::fopen(s->dataPath.c_str(), "rb"));
    if (!s->data)
      return fail(ErrorCode::Io, path + ": data file " + s->dataPath +
                                     " (ElementDataFile): cannot open: " + std::strerror(errno));
    auto dsize = fileSize(s->data.get(), s->dataPath);
    if (!dsize) return std::unexpected(dsize.error());
    s->dataStart = 0;
    s->dataAvailable = *dsize;
  }
  if (std::fseek(s->data.get(), static_cast<long>(s->dataStart), SEEK_SET) != 0) {
    return fail(ErrorCode::Io, s->dataPath + ": cannot seek to the pixel data");
  }
  const std::uint64_t need = s->layout.frames * s->layout.frameBytes();
  const std::string sizes =
      std::to_string(s->layout.frames) + " frames of " + std::to_string(s->layout.width) + "x" +
      std::to_string(s->layout.height) + "x" + std::to_string(s->layout.channels) + "x" +
      std::to_string(s->layout.bytesPerElement) + " bytes";
  if (!s->layout.isCompressed) {
    if (s->dataAvailable > need) {
      return fail(ErrorCode::BadInput, s->dataPath + ": the pixel data holds " +
                                           std::to_string(s->dataAvailable) + " bytes, " +
                                           std::to_string(s->dataAvailable - need) +
                                           " more than DimSize's " + sizes +
                                           " need: the frame count disagrees with the data");
    }
    if (s->dataAvailable < need) {
      s->warnings.push_back(
          s->dataPath + ": the pixel data holds " + std::to_string(s->dataAvailable) +
          " bytes of the " + std::to_string(need) + " that " + sizes + " need: frames from " +
          std::to_string(s->dataAvailable / std::max<std::uint64_t>(s->layout.frameBytes(), 1)) +
          " on are missing");
    }
  } else {
    s->zLimit = s->dataAvailable;
    if (!s->layout.compressedBytes) {
      s->warnings.push_back(
          path + ": CompressedData without CompressedDataSize: inflating to the end of the file");
    } else if (*s->layout.compressedBytes < s->dataAvailable) {
      return fail(
          ErrorCode::BadInput,
          s->dataPath + ": " + std::to_string(s->dataAvailable) + " bytes of compressed data, " +
              std::to_string(s->dataAvailable - *s->layout.compressedBytes) +
              " more than CompressedDataSize = " + std::to_string(*s->layout.compressedBytes));
    } else if (*s->layout.compressedBytes > s->dataAvailable) {
      s->warnings.push_back(
          s->dataPath + ": only " + std::to_string(s->dataAvailable) + " of CompressedDataSize = " +
          std::to_string(*s->layout.compressedBytes) + " bytes are present (the file is cut off)");
    }
    if (inflateInit(&s->zs) != Z_OK)
      return fail(ErrorCode::Io, path + ": zlib cannot start (out of memory)");
    s->zOpen = true;
    s->zIn.resize(kInflateChunk);
  }
  return SequenceReader(std::move(s));
}

Expected<bool> SequenceReader::next(Frame& out) {
  State& s = *state_;
  if (s.nextIndex >= s.layout.frames) {
    if (s.zOpen && !s.zEnded && !s.checkedEnd) {
      s.checkedEnd = true;
      if (auto r = s.finishStream(); !r) return std::unexpected(r.error());
    }
    return false;
  }
  const std::uint64_t i = s.nextIndex;
  if (auto r = s.readRaw(i); !r) return std::unexpected(r.error());
  if (auto r = s.readMeta(i, out); !r) return std::unexpected(r.error());
  s.convert(out);
  ++s.nextIndex;
  return true;
}

const SequenceHeader& SequenceReader::header() const { return state_->header; }
const SequenceLayout& SequenceReader::layout() const { return state_->layout; }
const std::string& SequenceReader::path() const { return state_->path; }
const std::vector<std::string>& SequenceReader::warnings() const { return state_->warnings; }

Expected<std::vector<TimedPose>> readTrackerPoses(const std::string& path,
                                                  const std::string& transformName,
                                                  std::size_t* skipped) {
  auto reader = SequenceReader::open(path, SequenceReadOptions{transformName});
  if (!reader) return std::unexpected(reader.error());
  const SequenceHeader& h = reader->header();
  const std::string name =
      transformName.empty() ? reader->layout().defaultTransformName : transformName;
  if (name.empty())
    return fail(ErrorCode::BadInput,
                path + ": no transform named (no DefaultFrameTransformName and no --transform)");
  std::vector<TimedPose> out;
  std::size_t skip = 0;
  for (std::uint64_t i = 0; i < reader->layout().frames; ++i) {
    const HeaderLine* ts = h.frameField(i, "Timestamp");
    const HeaderLine* tf = h.frameField(i, name);
    if (ts == nullptr || tf == nullptr || isInvalid(h.frameField(i, name + "Status"))) {
      ++skip;
      continue;
    }
    const std::optional<double> t = parseNumber(ts->value);
    if (!t) {
      return fail(ErrorCode::BadInput, path + ":" + std::to_string(ts->line) + ": Timestamp '" +
                                           ts->value + "' is not a number");
    }
    const auto m = parseMatrix16(tf->value);
    if (!m)
      return fail(ErrorCode::BadInput,
                  path + ":" + std::to_string(tf->line) + ": " + name + " is not 16 numbers");
    out.push_back(TimedPose{*t, *m});
  }
  std::stable_sort(out.begin(), out.end(), [](const TimedPose& a, const TimedPose& b) {
    return a.timestampS < b.timestampS;
  });
  if (skipped != nullptr) *skipped = skip;
  return out;
}

}  // namespace contessa::acquire
