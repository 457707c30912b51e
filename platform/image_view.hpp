// contessa::platform — a borrowed view of an 8-bit gray image (a frame's pixels).
// Shared vocabulary of acquire/ (frames) and recon/ (segmentation), which may not include
// each other.
#pragma once

#include <cstddef>
#include <cstdint>

namespace contessa {

/// 8-bit gray pixels, row-major, `strideBytes` from one row to the next (>= width).
/// Borrows `pixels`: valid as long as the owner (a Frame, a cv::Mat) keeps them. Plain data.
struct ImageView {
  const std::uint8_t* pixels = nullptr;
  int width = 0;
  int height = 0;
  int strideBytes = 0;

  [[nodiscard]] std::uint8_t at(int col, int row) const {
    return pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(strideBytes) +
                  static_cast<std::size_t>(col)];
  }
};

}  // namespace contessa
