// Shared helpers of the mesh readers and writers (see recon/detail/mesh_io_common.hpp).
#include "recon/detail/mesh_io_common.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <memory>
#include <system_error>
#include <utility>

namespace contessa::recon::detail {

// ---- errors ----

std::unexpected<Error> badInput(std::string_view name, std::string_view where,
                                std::string_view what) {
  std::string message(name);
  message += ": ";
  if (!where.empty()) {
    message += where;
    message += ": ";
  }
  message += what;
  return fail(ErrorCode::BadInput, std::move(message));
}

std::string lineRef(std::size_t line) { return "line " + std::to_string(line); }

std::string offsetRef(std::size_t offset) { return "byte offset " + std::to_string(offset); }

std::string quoted(std::string_view token) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
    } else {
      constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4U];
      out += kHex[c & 0xFU];
    }
  }
  if (token.size() > kMaxShown) out += "...";
  out += "'";
  return out;
}

// ---- files ----

namespace {
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
std::string osReason(int err) { return std::error_code(err, std::generic_category()).message(); }
}  // namespace

Expected<std::string> readFileCapped(const std::filesystem::path& path, std::uint64_t maxBytes) {
  const std::string name = path.string();
  errno = 0;
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(name.c_str(), "rb"));
  if (!file) return fail(ErrorCode::Io, name + ": cannot open: " + osReason(errno));
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return fail(ErrorCode::Io, name + ": cannot read: is a directory");
  }
  std::string data;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec) {
    if (size > maxBytes) {
      return fail(ErrorCode::BadInput, name + ": file is " + std::to_string(size) +
                                           " bytes, more than the limit of " +
                                           std::to_string(maxBytes));
    }
    data.reserve(static_cast<std::size_t>(size));
  }
  // Read to EOF rather than trusting the size: the file may change or be a pipe.
  char chunk[1 << 16];
  while (true) {
    const std::size_t got = std::fread(chunk, 1, sizeof chunk, file.get());
    data.append(chunk, got);
    if (data.size() > maxBytes) {
      return fail(ErrorCode::BadInput,
                  name + ": file is more than the limit of " + std::to_string(maxBytes) + " bytes");
    }
    if (got < sizeof chunk) {
      if (std::ferror(file.get()) != 0) {
        return fail(ErrorCode::Io, name + ": cannot read: " + osReason(errno));
      }
      break;
    }
  }
  return data;
}

Expected<void> validateForWrite(const StripMesh& mesh, const std::filesystem::path& path) {
  const std::size_t n = mesh.vertices.size();
  const auto where = [&](std::string_view what) {
    return fail(ErrorCode::BadInput, path.string() + ": cannot write mesh: " + std::string(what));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f v = mesh.vertices[i];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
      return where("vertex " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t i = 0; i < mesh.strips.size(); ++i) {
    const std::uint32_t s = mesh.strips[i];
    if (s != kRestart && s >= n) {
      return where("strip index " + std::to_string(s) + " at strips[" + std::to_string(i) +
                   "] is past the " + std::to_string(n) + " vertices");
    }
  }
  std::uint32_t bad = kRestart;
  forEachTriangle(mesh, [&](Triangle t) {
    for (const std::uint32_t i : {t.a, t.b, t.c}) {
      if (i >= n && bad == kRestart) bad = i;
    }
  });
  if (bad != kRestart) {
    return where("triangle index " + std::to_string(bad) + " is past the " + std::to_string(n) +
                 " vertices");
  }
  return {};
}

TmpFileWriter::TmpFileWriter(std::filesystem::path path, std::filesystem::path tmp, std::FILE* file)
    : path_(std::move(path)), tmp_(std::move(tmp)), file_(file) {
  buffer_.reserve(std::size_t{1} << 20U);
}

Expected<TmpFileWriter> TmpFileWriter::open(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  errno = 0;
  std::FILE* file = std::fopen(tmp.string().c_str(), "wb");
  if (file == nullptr) {
    return fail(ErrorCode::Io, tmp.string() + ": cannot create: " + osReason(errno));
  }
  return TmpFileWriter(path, std::move(tmp), file);
}

TmpFileWriter::TmpFileWriter(TmpFileWriter&& other) noexcept
    : path_(std::move(other.path_)),
      tmp_(std::move(other.tmp_)),
      file_(std::exchange(other.file_, nullptr)),
      buffer_(std::move(other.buffer_)),
      writeErrno_(other.writeErrno_) {}

TmpFileWriter& TmpFileWriter::operator=(TmpFileWriter&& other) noexcept {
  if (this != &other) {
    discard();
    path_ = std::move(other.path_);
    tmp_ = std::move(other.tmp_);
    file_ = std::exchange(other.file_, nullptr);
    buffer_ = std::move(other.buffer_);
    writeErrno_ = other.writeErrno_;
  }
  return *this;
}

TmpFileWriter::~TmpFileWriter() { discard(); }

void TmpFileWriter::discard() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void TmpFileWriter::put(std::string_view bytes) {
  buffer_.append(bytes);
  if (buffer_.size() >= (std::size_t{1} << 20U)) flush();
}

void TmpFileWriter::put(char c) {
  buffer_.push_back(c);
  if (buffer_.size() >= (std::size_t{1} << 20U)) flush();
}

void TmpFileWriter::putUint(std::uint64_t value) {
  char text[24];
  const auto r = std::to_chars(text, text + sizeof text, value);
  put(std::string_view(text, static_cast<std::size_t>(r.ptr - text)));
}

void TmpFileWriter::putFloat(float value) {
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, value);
  put(std::string_view(text, static_cast<std::size_t>(r.ptr - text)));
}

void TmpFileWriter::putXyzLine(const Vec3f& v) {
  putFloat(v.x);
  put(' ');
  putFloat(v.y);
  put(' ');
  putFloat(v.z);
  put('\n');
}

void TmpFileWriter::flush() {
  if (file_ == nullptr || buffer_.empty()) return;
  if (writeErrno_ == 0) {
    errno = 0;
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
      writeErrno_ = errno != 0 ? errno : EIO;
    }
  }
  buffer_.clear();
}

Expected<void> TmpFileWriter::commit() {
  const std::string tmpName = tmp_.string();
  if (file_ == nullptr) return fail(ErrorCode::Io, tmpName + ": already closed");
  flush();
  if (writeErrno_ == 0) {
    errno = 0;
    if (std::fflush(file_) != 0) writeErrno_ = errno != 0 ? errno : EIO;
  }
  if (writeErrno_ != 0) {
    const int err = writeErrno_;
    discard();
    return fail(ErrorCode::Io, tmpName + ": cannot write: " + osReason(err));
  }
  errno = 0;
  const int closed = std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  if (closed != 0) {
    const int err = errno != 0 ? errno : EIO;
    std::filesystem::remove(tmp_, ec);
    return fail(ErrorCode::Io, tmpName + ": cannot close: " + osReason(err));
  }
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
    return fail(ErrorCode::Io,
                path_.string() + ": cannot rename " + tmpName + " into place: " + ec.message());
  }
  return {};
}

// ---- text ----

bool equalsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i];
    char y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string_view nextToken(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && isSpace(rest[i])) ++i;
  std::size_t j = i;
  while (j < rest.size() && !isSpace(rest[j])) ++j;
  const std::string_view token = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return token;
}

std::string_view TextScanner::next() {
  while (pos_ < text_.size() && isSpace(text_[pos_])) {
    if (text_[pos_] == '\n') ++currentLine_;
    ++pos_;
  }
  tokenLine_ = currentLine_;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

bool TextScanner::nextLine(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  tokenLine_ = currentLine_;
  std::size_t end = text_.find('\n', pos_);
  std::size_t after = end;
  if (end == std::string_view::npos) {
    end = text_.size();
    after = end;
  } else {
    after = end + 1;
    ++currentLine_;
  }
  line = text_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = after;
  return true;
}

namespace {
// from_chars rejects a leading '+', which some writers emit; accept it before a digit or '.'.
std::string_view dropPlus(std::string_view token) {
  if (token.size() >= 2 && token[0] == '+' && token[1] != '-' && token[1] != '+') {
    token.remove_prefix(1);
  }
  return token;
}

template <class F>
NumStatus parseReal(std::string_view token, F& out) {
  token = dropPlus(token);
  if (token.empty()) return NumStatus::Malformed;
  F value{};
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, value);
  if (r.ptr != end) return NumStatus::Malformed;
  if (r.ec == std::errc::result_out_of_range) return NumStatus::OutOfRange;
  if (r.ec != std::errc{}) return NumStatus::Malformed;
  if (!std::isfinite(value)) return NumStatus::NotFinite;
  out = value;
  return NumStatus::Ok;
}
}  // namespace

NumStatus parseFloat(std::string_view token, float& out) {
  const NumStatus status = parseReal(token, out);
  if (status != NumStatus::OutOfRange) return status;
  // from_chars<float> also reports underflow (1e-50) as out of range; a value that small is
  // a valid coordinate that rounds to zero. Tell it from overflow through double.
  double wide = 0.0;
  if (parseReal(token, wide) != NumStatus::Ok) return NumStatus::OutOfRange;
  const auto narrow = static_cast<float>(wide);
  if (!std::isfinite(narrow)) return NumStatus::OutOfRange;
  out = narrow;
  return NumStatus::Ok;
}

NumStatus parseDouble(std::string_view token, double& out) { return parseReal(token, out); }

bool parseInt(std::string_view token, std::int64_t& out) {
  token = dropPlus(token);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, out);
  return r.ec == std::errc{} && r.ptr == end;
}

std::string badNumberText(std::string_view token, NumStatus status) {
  switch (status) {
    case NumStatus::NotFinite:
      return quoted(token) + " is not finite";
    case NumStatus::OutOfRange:
      return quoted(token) + " is out of range";
    case NumStatus::Ok:
    case NumStatus::Malformed:
      break;
  }
  return quoted(token) + " is not a number";
}

}  // namespace contessa::recon::detail
