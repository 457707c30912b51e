// Synthetic B-mode frames: echogenicity map times fully developed speckle (the envelope of a
// Gaussian-filtered complex white noise, i.e. Rayleigh amplitude with the PSF's correlation —
// the standard model of J. W. Goodman, "Speckle Phenomena in Optics", ch. 3).
#include "recon/segment_synthetic.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace contessa::recon {

GrayImage renderSpeckleFrame(const SpeckleFrameSpec& spec,
                             const std::function<bool(double col, double row)>& isInside) {
  GrayImage out;
  if (spec.width <= 0 || spec.height <= 0) return out;
  const int w = spec.width, h = spec.height;
  cv::Mat echo(h, w, CV_32F), re(h, w, CV_32F), im(h, w, CV_32F);
  for (int r = 0; r < h; ++r) {
    float* e = echo.ptr<float>(r);
    for (int c = 0; c < w; ++c) {
      int hits = 0;
      for (const double dy : {-0.25, 0.25}) {
        for (const double dx : {-0.25, 0.25}) hits += isInside(c + dx, r + dy) ? 1 : 0;
      }
      const double f = hits / 4.0;
      e[c] = static_cast<float>(f * spec.targetGray + (1.0 - f) * spec.backgroundGray);
    }
  }
  if (spec.blurPx > 0.0)
    cv::GaussianBlur(echo, echo, cv::Size(0, 0), spec.blurPx, spec.blurPx, cv::BORDER_REPLICATE);
  std::mt19937 rng(spec.seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  for (int r = 0; r < h; ++r) {
    float* a = re.ptr<float>(r);
    float* b = im.ptr<float>(r);
    for (int c = 0; c < w; ++c) {
      a[c] = normal(rng);
      b[c] = normal(rng);
    }
  }
  if (spec.grainPx > 0.0) {
    cv::GaussianBlur(re, re, cv::Size(0, 0), spec.grainPx, spec.grainPx, cv::BORDER_REFLECT);
    cv::GaussianBlur(im, im, cv::Size(0, 0), spec.grainPx, spec.grainPx, cv::BORDER_REFLECT);
  }
  // Rayleigh amplitude: mean = s * sqrt(pi / 2) for components of deviation s.
  cv::Mat amplitude;
  cv::magnitude(re, im, amplitude);
  const double mean = cv::mean(amplitude)[0];
  const double scale = mean > 0.0 ? 1.0 / mean : 1.0;
  out.width = w;
  out.height = h;
  out.pixels.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int r = 0; r < h; ++r) {
    const float* e = echo.ptr<float>(r);
    const float* s = amplitude.ptr<float>(r);
    for (int c = 0; c < w; ++c) {
      const double v = e[c] * s[c] * scale;
      out.pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) +
                 static_cast<std::size_t>(c)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return out;
}

}  // namespace contessa::recon
