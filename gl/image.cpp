// contessa::gl — PNG output through OpenCV's imgcodecs (image.hpp). OpenCV types stay in this
// file (STYLE.md: OpenCV inside segmentation and image I/O only).
#include "gl/image.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstdio>
#include <system_error>

namespace contessa::gl {

Expected<void> writePng(const RgbaImage& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() !=
          4U * static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    return fail(ErrorCode::BadInput, path.string() + ": no picture to write (empty image)");
  }
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    auto* row = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.width; ++x) {
      row[3 * x + 0] = image.at(x, y, 2);
      row[3 * x + 1] = image.at(x, y, 1);
      row[3 * x + 2] = image.at(x, y, 0);
    }
  }
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::vector<std::uint8_t> encoded;
  bool ok = false;
  try {
    ok = cv::imencode(".png", bgr, encoded);
  } catch (const cv::Exception& e) {
    return fail(ErrorCode::Io, path.string() + ": PNG encoding failed: " + e.what());
  }
  if (!ok) return fail(ErrorCode::Io, path.string() + ": PNG encoding failed");
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    return fail(ErrorCode::Io, path.string() + ": cannot create " + tmp.string() + ": " +
                                   std::generic_category().message(errno));
  }
  const bool written = std::fwrite(encoded.data(), 1, encoded.size(), f) == encoded.size();
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!written || !closed) {
    std::filesystem::remove(tmp, ec);
    return fail(ErrorCode::Io, path.string() + ": write failed (disk full?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return fail(ErrorCode::Io,
                path.string() + ": cannot rename the finished file: " + ec.message());
  }
  return {};
}

}  // namespace contessa::gl
