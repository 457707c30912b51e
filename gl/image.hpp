// contessa::gl — a rendered picture and its PNG file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "platform/error.hpp"

namespace contessa::gl {

/// 8-bit RGBA pixels, top row first, rows packed (stride 4 * width). Plain data.
struct RgbaImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;

  /// Pixel (x, y), y from the top; channel c in 0..3. No bounds check beyond assert.
  [[nodiscard]] std::uint8_t at(int x, int y, int c) const {
    return rgba[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(x)) *
                    4U +
                static_cast<std::size_t>(c)];
  }
  friend bool operator==(const RgbaImage&, const RgbaImage&) = default;
};

/// Writes `image` as a PNG (RGB, alpha dropped: pictures are opaque) at `path`, through
/// "<path>.tmp" renamed over it, so a failure never leaves a partial file.
/// Errors: BadInput for an empty image; Io naming the path when it cannot be written.
/// Any thread; the image is borrowed for the call.
[[nodiscard]] Expected<void> writePng(const RgbaImage& image, const std::filesystem::path& path);

}  // namespace contessa::gl
