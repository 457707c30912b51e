// contessa::recon — synthetic B-mode-like frames with a known truth, for segmentation tests and
// benchmarks: a region of one echogenicity in a background of another, with fully developed
// (Rayleigh) speckle of a given grain and a point-spread blur.
#pragma once

#include <cstdint>
#include <functional>

#include "recon/segment_image.hpp"

namespace contessa::recon {

/// What renderSpeckleFrame draws. Plain data.
struct SpeckleFrameSpec {
  int width = 640;
  int height = 480;
  double backgroundGray = 140.0;  ///< mean gray level outside the region
  double targetGray = 50.0;       ///< mean gray level inside (darker: a cyst; brighter: a mass)
  double grainPx = 1.5;           ///< speckle correlation length (Gaussian sigma of the PSF), px
  double blurPx = 1.0;            ///< extra blur of the echogenicity map (soft boundaries), px
  std::uint32_t seed = 1;         ///< noise seed: same spec, same image
};

/// Renders a width x height frame: echogenicity e(col, row) = targetGray where `isInside`
/// (sampled 4 times per pixel, then blurred by blurPx), backgroundGray elsewhere, times a
/// speckle field of mean 1 — the magnitude of complex white Gaussian noise filtered by a
/// Gaussian of sigma grainPx (Rayleigh distributed, fully developed speckle) — clamped to
/// 0..255. `isInside` receives pixel coordinates (col, row; pixel centres at integers) and is
/// called width * height * 4 times. Deterministic for a given spec. Thread rules: reentrant.
/// Returns an empty image for a non-positive size.
[[nodiscard]] GrayImage renderSpeckleFrame(
    const SpeckleFrameSpec& spec, const std::function<bool(double col, double row)>& isInside);

}  // namespace contessa::recon
