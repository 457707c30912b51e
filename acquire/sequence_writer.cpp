// Crash-safe sequence recording (see sequence_writer.hpp; format in FORMATS.md).
// Why this layout: a metafile's per-frame fields live in the header, before the pixels, so a
// single file cannot grow frame by frame. PLUS therefore buffers header and pixels in
// temporary files and joins them on close, and a crash loses the recording. Here the header
// (.mhd) and the pixels (.raw/.zraw) are two files that both grow by appending: each frame's
// header block is written before its pixels, so after a crash every frame with whole pixels
// has its whole block, and recoverRecording only has to count frames and finish the header.
#include "acquire/sequence_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "acquire/sequence_header.hpp"
#include "platform/log.hpp"

namespace contessa::acquire {
namespace {

constexpr int kPadWidth = 20;  // digits a padded count may grow to (PLUS pads too, narrower)
constexpr const char* kDataFileKey = "ContessaRecordingDataFile";

class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      reset();
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_ = -1;
};

// write(2) until done; -errno on failure (thin wrapper: the caller writes the message).
int writeAll(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return -errno;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}

int pwriteAll(int fd, const std::string& s, off_t at) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t w = ::pwrite(fd, s.data() + done, s.size() - done, at + static_cast<off_t>(done));
    if (w < 0) {
      if (errno == EINTR) continue;
      return -errno;
    }
    done += static_cast<std::size_t>(w);
  }
  return 0;
}

std::string padded(std::uint64_t v) {
  std::string s = std::to_string(v);
  if (s.size() < kPadWidth) s.append(kPadWidth - s.size(), ' ');
  return s;
}

bool endsWith(const std::string& s, const std::string& t) {
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

// "<dir>/X.igs.mhd" -> "X"; the data file is "X.raw" / "X.zraw" (as PLUS names it).
std::string stemOf(const std::string& headerPath) {
  std::string name = std::filesystem::path(headerPath).filename().string();
  for (const char* ext : {".igs.mhd", ".seq.mhd", ".mhd"}) {
    if (endsWith(name, ext)) return name.substr(0, name.size() - std::strlen(ext));
  }
  return name;
}

std::string formatMatrix(const Mat4& m) {
  std::ostringstream os;
  os.precision(9);
  for (std::size_t i = 0; i < 16; ++i) os << (i ? " " : "") << m.m[i];
  return os.str();
}

Expected<void> checkField(const SequenceField& f) {
  auto bad = [](const std::string& s) { return s.find_first_of("\n\r") != std::string::npos; };
  if (f.first.empty() || f.first.find('=') != std::string::npos || bad(f.first) || bad(f.second) ||
      f.first.size() + f.second.size() > 900) {
    return fail(ErrorCode::BadInput,
                "sequence field '" + f.first.substr(0, 40) +
                    "': keys need no '=', keys and values one line each, under 900 characters");
  }
  return {};
}

std::string ioMessage(const std::string& path, const char* what, int negErrno) {
  return path + ": cannot " + what + ": " + std::strerror(-negErrno);
}

}  // namespace

struct SequenceWriter::State {
  std::string finalPath, headerPath, dataPath, dataName;
  bool joinToMha = false;
  int width = 0, height = 0;
  SequenceWriterOptions options;
  Fd header, data;
  std::uint64_t frames = 0, compressedBytes = 0;
  off_t dimSizeAt = 0, compressedSizeAt = 0, headerEnd = 0;
  z_stream zs{};
  bool zOpen = false;
  std::vector<std::uint8_t> zOut;
  bool closed = false;

  ~State() {
    if (zOpen) deflateEnd(&zs);
  }

  Expected<void> appendHeader(const std::string& s) {
    if (int rc = writeAll(header.get(), s.data(), s.size()); rc < 0)
      return fail(ErrorCode::Io, ioMessage(headerPath, "write", rc));
    headerEnd += static_cast<off_t>(s.size());
    return {};
  }

  Expected<void> deflateOut(const std::uint8_t* p, std::size_t n, int flush) {
    zs.next_in = const_cast<Bytef*>(p);
    zs.avail_in = static_cast<uInt>(n);
    do {
      zs.next_out = zOut.data();
      zs.avail_out = static_cast<uInt>(zOut.size());
      const int rc = deflate(&zs, flush);
      if (rc == Z_STREAM_ERROR) return fail(ErrorCode::Io, dataPath + ": zlib deflate failed");
      const std::size_t have = zOut.size() - zs.avail_out;
      if (int w = writeAll(data.get(), zOut.data(), have); w < 0)
        return fail(ErrorCode::Io, ioMessage(dataPath, "write", w));
      compressedBytes += have;
    } while (zs.avail_out == 0);
    return {};
  }
};

SequenceWriter::SequenceWriter(std::unique_ptr<State> state) : state_(std::move(state)) {}
SequenceWriter::SequenceWriter(SequenceWriter&&) noexcept = default;
SequenceWriter& SequenceWriter::operator=(SequenceWriter&&) noexcept = default;
SequenceWriter::~SequenceWriter() {
  if (state_ && !state_->closed) {
    if (auto r = close(); !r) log::warn("sequence writer: " + r.error().message);
  }
}

std::uint64_t SequenceWriter::framesWritten() const { return state_ ? state_->frames : 0; }

Expected<SequenceWriter> SequenceWriter::open(const std::string& path, int width, int height,
                                              const SequenceWriterOptions& options) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    return fail(ErrorCode::BadInput, path + ": frame size " + std::to_string(width) + "x" +
                                         std::to_string(height) + " out of range (1..16384)");
  }
  for (const SequenceField& f : options.globalFields) {
    if (auto r = checkField(f); !r) return std::unexpected(r.error().withContext(path));
  }
  if (options.transformName.empty() ||
      options.transformName.find_first_of(" =\n") != std::string::npos) {
    return fail(ErrorCode::BadInput,
                path + ": transform name '" + options.transformName + "' must be one word");
  }
  auto s = std::make_unique<State>();
  s->finalPath = path;
  s->width = width;
  s->height = height;
  s->options = options;
  if (endsWith(path, ".mha")) {
    s->joinToMha = true;
    s->headerPath = path + ".part.mhd";
  } else if (endsWith(path, ".mhd")) {
    s->headerPath = path;
  } else {
    return fail(ErrorCode::BadInput,
                path + ": a recording ends in .mha, .igs.mha, .mhd or .igs.mhd");
  }
  s->dataName = stemOf(s->headerPath) + (options.compress ? ".zraw" : ".raw");
  s->dataPath = (std::filesystem::path(s->headerPath).parent_path() / s->dataName).string();
  s->header = Fd(::open(s->headerPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (s->header.get() < 0)
    return fail(ErrorCode::Io, s->headerPath + ": cannot create: " + std::strerror(errno));
  s->data = Fd(::open(s->dataPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (s->data.get() < 0)
    return fail(ErrorCode::Io, s->dataPath + ": cannot create: " + std::strerror(errno));
  std::string h =
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  h += std::string("CompressedData = ") + (options.compress ? "True" : "False") + "\n";
  if (options.compress) {
    h += "CompressedDataSize = ";
    s->compressedSizeAt = static_cast<off_t>(h.size());
    h += padded(0) + "\n";
  }
  h += "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\nCenterOfRotation = 0 0 "
       "0\nAnatomicalOrientation = RAI\n";
  h += "ElementSpacing = 1 1 1\n";
  h += "DimSize = " + std::to_string(width) + " " + std::to_string(height) + " ";
  s->dimSizeAt = static_cast<off_t>(h.size());
  h += padded(0) + "\n";
  h += "ElementType = MET_UCHAR\nKinds = domain domain list\n";
  std::string custom = "DefaultFrameTransformName " + std::string(kDataFileKey);
  for (const SequenceField& f : options.globalFields) custom += " " + f.first;
  h += "CustomFieldNames = " + custom + "\n";
  h += "DefaultFrameTransformName = " + options.transformName + "\n";
  h += std::string(kDataFileKey) + " = " + s->dataName + "\n";
  for (const SequenceField& f : options.globalFields) h += f.first + " = " + f.second + "\n";
  if (auto r = s->appendHeader(h); !r) return std::unexpected(r.error());
  if (options.compress) {
    // Level 1: recording runs beside acquisition; speckle barely compresses at higher levels.
    if (deflateInit(&s->zs, Z_BEST_SPEED) != Z_OK)
      return fail(ErrorCode::Io, path + ": zlib cannot start");
    s->zOpen = true;
    s->zOut.resize(256u << 10);
  }
  return SequenceWriter(std::move(s));
}

Expected<void> SequenceWriter::append(const Frame& frame,
                                      std::span<const SequenceField> extraFields) {
  if (!state_ || state_->closed)
    return fail(ErrorCode::BadInput, "sequence writer: append after close");
  State& s = *state_;
  if (frame.width != s.width || frame.height != s.height || frame.strideBytes < frame.width ||
      frame.pixels.size() <
          static_cast<std::size_t>(frame.strideBytes) * static_cast<std::size_t>(frame.height - 1) +
              static_cast<std::size_t>(frame.width)) {
    return fail(ErrorCode::BadInput, s.finalPath + ": frame " + std::to_string(s.frames) + " is " +
                                         std::to_string(frame.width) + "x" +
                                         std::to_string(frame.height) + ", the recording " +
                                         std::to_string(s.width) + "x" + std::to_string(s.height) +
                                         " (or its buffer is short)");
  }
  for (const SequenceField& f : extraFields) {
    if (auto r = checkField(f); !r) return std::unexpected(r.error().withContext(s.finalPath));
  }
  char prefix[40];
  std::snprintf(prefix, sizeof prefix, "Seq_Frame%04llu_",
                static_cast<unsigned long long>(s.frames));
  std::ostringstream b;
  b.precision(15);
  if (frame.hasTimestamp)
    b << prefix << "Timestamp = " << static_cast<double>(frame.timestampNs) * 1e-9 << "\n";
  b << prefix << "FrameNumber = " << frame.index << "\n";
  b << prefix << s.options.transformName << " = "
    << formatMatrix(frame.hasPose ? frame.pose : Mat4::identity()) << "\n";
  b << prefix << s.options.transformName << "Status = " << (frame.hasPose ? "OK" : "INVALID")
    << "\n";
  b << prefix << "ImageStatus = " << (frame.isValid ? "OK" : "INVALID") << "\n";
  for (const SequenceField& f : extraFields) b << prefix << f.first << " = " << f.second << "\n";
  // Header block first, pixels second: a frame with pixels on disk always has its block.
  if (auto r = s.appendHeader(b.str()); !r) return r;
  if (frame.strideBytes == s.width) {  // contiguous: one write, or one deflate call
    const std::size_t n = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height);
    if (s.options.compress) {
      if (auto r = s.deflateOut(frame.pixels.data(), n, Z_FULL_FLUSH); !r) return r;
    } else if (int w = writeAll(s.data.get(), frame.pixels.data(), n); w < 0) {
      return fail(ErrorCode::Io, ioMessage(s.dataPath, "write", w));
    }
    ++s.frames;
    return {};
  }
  for (int row = 0; row < s.height; ++row) {
    const std::uint8_t* p = frame.pixels.data() + static_cast<std::size_t>(row) *
                                                      static_cast<std::size_t>(frame.strideBytes);
    if (s.options.compress) {
      if (auto r = s.deflateOut(p, static_cast<std::size_t>(s.width),
                                row + 1 == s.height ? Z_FULL_FLUSH : Z_NO_FLUSH);
          !r)
        return r;
    } else if (int w = writeAll(s.data.get(), p, static_cast<std::size_t>(s.width)); w < 0) {
      return fail(ErrorCode::Io, ioMessage(s.dataPath, "write", w));
    }
  }
  ++s.frames;
  return {};
}

namespace {

// Joins a finished .mhd + data pair into one .mha (ElementDataFile = LOCAL), via a temporary
// file renamed into place, then removes the pair.
Expected<void> joinPair(const std::string& headerPath, const std::string& dataPath,
                        const std::string& mhaPath) {
  std::ifstream hin(headerPath, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(hin)), std::istreambuf_iterator<char>());
  const std::size_t at = text.rfind("ElementDataFile = ");
  if (at == std::string::npos)
    return fail(ErrorCode::BadInput, headerPath + ": no ElementDataFile line to join");
  text.resize(at);
  // The pair's data-file note is stale in a joined file: drop it.
  const std::string note = std::string(kDataFileKey) + " = ";
  if (const std::size_t k = text.find("\n" + note); k != std::string::npos) {
    text.erase(k + 1, text.find('\n', k + 1) - k);
  }
  if (const std::size_t k = text.find(" " + std::string(kDataFileKey)); k != std::string::npos) {
    text.erase(k, 1 + std::strlen(kDataFileKey));
  }
  text += "ElementDataFile = LOCAL\n";
  const std::string tmp = mhaPath + ".tmp";
  Fd out(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (out.get() < 0) return fail(ErrorCode::Io, tmp + ": cannot create: " + std::strerror(errno));
  if (int rc = writeAll(out.get(), text.data(), text.size()); rc < 0)
    return fail(ErrorCode::Io, ioMessage(tmp, "write", rc));
  Fd in(::open(dataPath.c_str(), O_RDONLY | O_CLOEXEC));
  if (in.get() < 0) return fail(ErrorCode::Io, dataPath + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> buf(1u << 20);
  for (;;) {
    const ssize_t n = ::read(in.get(), buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fail(ErrorCode::Io, dataPath + ": cannot read: " + std::strerror(errno));
    if (n == 0) break;
    if (int rc = writeAll(out.get(), buf.data(), static_cast<std::size_t>(n)); rc < 0)
      return fail(ErrorCode::Io, ioMessage(tmp, "write", rc));
  }
  if (::fsync(out.get()) != 0)
    return fail(ErrorCode::Io, tmp + ": cannot fsync: " + std::strerror(errno));
  out.reset();
  if (::rename(tmp.c_str(), mhaPath.c_str()) != 0)
    return fail(ErrorCode::Io, mhaPath + ": cannot rename into place: " + std::strerror(errno));
  ::unlink(headerPath.c_str());
  ::unlink(dataPath.c_str());
  return {};
}

}  // namespace

Expected<void> SequenceWriter::close() {
  if (!state_ || state_->closed) return {};
  State& s = *state_;
  s.closed = true;
  if (s.options.compress) {
    if (auto r = s.deflateOut(nullptr, 0, Z_FINISH); !r) return r;
    if (int rc = pwriteAll(s.header.get(), padded(s.compressedBytes), s.compressedSizeAt); rc < 0)
      return fail(ErrorCode::Io, ioMessage(s.headerPath, "write", rc));
  }
  if (int rc = pwriteAll(s.header.get(), padded(s.frames), s.dimSizeAt); rc < 0)
    return fail(ErrorCode::Io, ioMessage(s.headerPath, "write", rc));
  if (auto r = s.appendHeader("ElementDataFile = " + s.dataName + "\n"); !r) return r;
  if (::fsync(s.data.get()) != 0 || ::fsync(s.header.get()) != 0)
    return fail(ErrorCode::Io, s.headerPath + ": cannot fsync: " + std::strerror(errno));
  s.header.reset();
  s.data.reset();
  if (s.joinToMha) return joinPair(s.headerPath, s.dataPath, s.finalPath);
  return {};
}

Expected<RecoveryReport> recoverRecording(const std::string& headerPath) {
  std::ifstream hin(headerPath, std::ios::binary);
  if (!hin) return fail(ErrorCode::Io, headerPath + ": cannot open: " + std::strerror(errno));
  std::string text((std::istreambuf_iterator<char>(hin)), std::istreambuf_iterator<char>());
  hin.close();
  // Keep whole lines only (a crash may cut the last one).
  const std::size_t lastNl = text.rfind('\n');
  text.resize(lastNl == std::string::npos ? 0 : lastNl + 1);
  if (text.rfind("ObjectType", 0) != 0)
    return fail(ErrorCode::BadInput, headerPath + ": not a sequence header");
  if (text.find("\nElementDataFile") != std::string::npos) {
    return fail(
        ErrorCode::BadInput,
        headerPath +
            ": the recording is complete (it has an ElementDataFile line); nothing to recover");
  }
  auto parsed = parseSequenceHeader(text + "ElementDataFile = LOCAL\n", headerPath);
  if (!parsed) return std::unexpected(parsed.error());
  const HeaderLine* dataKey = parsed->find(kDataFileKey);
  const HeaderLine* dim = parsed->find("DimSize");
  if (dataKey == nullptr || dim == nullptr) {
    return fail(ErrorCode::BadInput, headerPath + ": not a recording made by contessa (no " +
                                         std::string(kDataFileKey) + " or DimSize)");
  }
  int w = 0, h = 0;
  if (std::sscanf(dim->value.c_str(), "%d %d", &w, &h) != 2 || w <= 0 || h <= 0) {
    return fail(ErrorCode::BadInput, headerPath + ": DimSize '" + dim->value + "' unreadable");
  }
  const bool compressed =
      parsed->find("CompressedData") != nullptr && parsed->find("CompressedData")->value == "True";
  const std::string dataPath =
      (std::filesystem::path(headerPath).parent_path() / dataKey->value).string();
  const std::uint64_t frameBytes = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  RecoveryReport rep;
  std::uint64_t compressedSize = 0;
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(dataPath, ec);
  if (ec) return fail(ErrorCode::Io, dataPath + ": " + ec.message());
  if (!compressed) {
    rep.frames = size / frameBytes;
    rep.bytesDropped = size - rep.frames * frameBytes;
    if (::truncate(dataPath.c_str(), static_cast<off_t>(rep.frames * frameBytes)) != 0) {
      return fail(ErrorCode::Io, dataPath + ": cannot truncate: " + std::strerror(errno));
    }
  } else {
    // Inflate what is there (each frame ended with a full flush), then write the whole
    // frames again as one finished stream.
    std::ifstream din(dataPath, std::ios::binary);
    std::vector<std::uint8_t> in((std::istreambuf_iterator<char>(din)),
                                 std::istreambuf_iterator<char>());
    std::vector<std::uint8_t> pixels;
    z_stream zs{};
    if (inflateInit(&zs) != Z_OK) return fail(ErrorCode::Io, "zlib cannot start");
    zs.next_in = in.data();
    zs.avail_in = static_cast<uInt>(in.size());
    std::vector<std::uint8_t> chunk(1u << 20);
    for (;;) {
      zs.next_out = chunk.data();
      zs.avail_out = static_cast<uInt>(chunk.size());
      const int rc = inflate(&zs, Z_NO_FLUSH);
      pixels.insert(pixels.end(), chunk.data(), chunk.data() + (chunk.size() - zs.avail_out));
      if (rc != Z_OK) break;  // end, cut-off input (Z_BUF_ERROR) or damage: keep what inflated
    }
    inflateEnd(&zs);
    rep.frames = pixels.size() / frameBytes;
    rep.bytesDropped = in.size() - zs.total_in;
    pixels.resize(rep.frames * frameBytes);
    uLongf outLen = compressBound(static_cast<uLong>(pixels.size()));
    std::vector<std::uint8_t> out(outLen);
    if (compress2(out.data(), &outLen, pixels.data(), static_cast<uLong>(pixels.size()),
                  Z_DEFAULT_COMPRESSION) != Z_OK) {
      return fail(ErrorCode::Io, dataPath + ": zlib cannot compress the recovered frames");
    }
    compressedSize = outLen;
    std::ofstream dout(dataPath, std::ios::binary | std::ios::trunc);
    dout.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(outLen));
    if (!dout) return fail(ErrorCode::Io, dataPath + ": cannot write the recovered data");
  }
  // Rewrite the header: only blocks of frames with pixels, the counts, ElementDataFile last.
  std::istringstream lines(text);
  std::string line, outText;
  while (std::getline(lines, line)) {
    unsigned long long idx = 0;
    if (std::sscanf(line.c_str(), "Seq_Frame%llu_", &idx) == 1 && idx >= rep.frames) continue;
    if (line.rfind("DimSize = ", 0) == 0)
      line = "DimSize = " + std::to_string(w) + " " + std::to_string(h) + " " + padded(rep.frames);
    if (line.rfind("CompressedDataSize = ", 0) == 0)
      line = "CompressedDataSize = " + padded(compressedSize);
    outText += line + "\n";
  }
  outText += "ElementDataFile = " + dataKey->value + "\n";
  const std::string tmp = headerPath + ".tmp";
  {
    std::ofstream hout(tmp, std::ios::binary | std::ios::trunc);
    hout << outText;
    if (!hout) return fail(ErrorCode::Io, tmp + ": cannot write");
  }
  if (::rename(tmp.c_str(), headerPath.c_str()) != 0)
    return fail(ErrorCode::Io, headerPath + ": cannot replace: " + std::strerror(errno));
  return rep;
}

}  // namespace contessa::acquire
