// contessa::recon — 8-bit gray images for segmentation: reading image files (PNG, JPEG, ...),
// drawing contours back into a pixel mask, and the Dice overlap of two masks. For tests,
// benchmarks and the accuracy checks of segment.hpp; OpenCV stays inside the .cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

#include "platform/error.hpp"
#include "platform/image_view.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// An owned 8-bit gray image, row-major, rows packed (stride = width). Plain data.
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< width * height bytes

  /// A view of the pixels; valid until this image is resized, moved or destroyed.
  [[nodiscard]] ImageView view() const { return ImageView{pixels.data(), width, height, width}; }
};

/// Reads an image file in any format OpenCV's imgcodecs decodes (PNG, JPEG, BMP, TIFF, ...)
/// and converts it to 8-bit gray: colour by luminance (0.299 R + 0.587 G + 0.114 B, so an
/// indexed PNG reads as the gray of its palette colours), 16-bit by dropping the low byte.
/// Errors: Io when the file is missing or cannot be decoded (the message names the path).
/// Thread rules: reentrant.
[[nodiscard]] Expected<GrayImage> readGrayImage(const std::filesystem::path& path);

/// Draws closed contours (mm) into a width x height mask `out` (resized, its memory reused):
/// 255 where a pixel centre (col, row) — mapped to mm by pose.apply(col, row, 0) — lies inside
/// an odd number of contours (even-odd: holes stay empty), 0 elsewhere. Only the in-plane part
/// of the pose is used (its x, y rows); a pose whose in-plane part is singular, a non-positive
/// size or degenerate contours give an all-0 mask. Thread rules: reentrant; allocates only to
/// grow `out` and a crossing list.
void rasterizeContours(std::span<const Polygon> contoursMm, const Mat4& pose, int width, int height,
                       GrayImage& out);

/// Dice overlap 2|A∩B| / (|A| + |B|) of two masks of the same size, a pixel being in a mask
/// when it is non-zero: 1 for identical masks, 0 for disjoint ones, 1 when both are empty,
/// 0 when the sizes differ. Thread rules: pure.
[[nodiscard]] double diceCoefficient(ImageView a, ImageView b);

/// A width x height mask: 255 where isInside(col, row) holds at the pixel centre, else 0
/// (a truth region given as a predicate in pixels). Thread rules: reentrant.
[[nodiscard]] GrayImage maskWhere(int width, int height,
                                  const std::function<bool(double, double)>& isInside);

/// Dice of a segmentation (contours in mm, drawn through `pose` as rasterizeContours does)
/// against a truth mask of the frame's size. Thread rules: reentrant.
[[nodiscard]] double contourDice(const SliceContours& contours, const Mat4& pose,
                                 const GrayImage& truth);

}  // namespace contessa::recon
