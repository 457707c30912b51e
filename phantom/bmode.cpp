// The B-mode image model: a convolution model of pulse-echo imaging with parallel beams.
//
// Method (J. C. Bamber and R. J. Dickinson, "Ultrasonic B-scanning: a computer simulation",
// Phys. Med. Biol. 25(3), 1980; J. A. Jensen, "A model for the propagation and scattering of
// ultrasound in tissue", JASA 89(1), 1991), with a separable, depth-invariant PSF: the received RF
// is the scatterer map convolved with a point-spread function h(x, y) = g_lat(x) g_ax(y) cos(2 k
// y), k = 2 pi / wavelength, and the B-mode image is its envelope, log-compressed. We convolve with
// the complex kernel g_ax(y) exp(i 2 k y) instead and take |I + iQ|: that is the envelope of the
// analytic signal (the Hilbert-transform route) without sampling the carrier, whose two-way period
// (half a wavelength, ~0.12 mm at 6.5 MHz) is finer than a 0.2 mm pixel. That puts every
// scatterer at its pixel's centre and samples the carrier's phase on the pixel grid, which
// aliases: the phase step between two rows, 4 pi pixel / wavelength, is 0.69 turns at 6.5 MHz
// but 0.08 at 8 MHz (0.2 mm pixels), where a specular interface's two tent pixels echo in phase
// (3.7 dB brighter than at 6.5 MHz; see BModeOptions::randomPhase). With randomPhase the model
// is the baseband one instead: the demodulated echo of a scatterer at depth y_n is
// a_n g_ax(y - y_n) exp(-i 2 k y_n), so each scatterer carries a uniform random phase (its
// depth within the pixel), each specular echo the phase of its surface point's depth, and the
// axial kernel is the real envelope g_ax; the frequency then enters only through those
// surface phases and the attenuation.
//
// Levels: the background tissue's rms envelope is known in closed form (a sum of independent
// scatterers: E|s|^2 = density E[a^2] sum g_lat^2 sum g_ax^2), so every dB knob is relative to
// it and a frame's gray levels don't depend on what else is in the frame (a fixed-gain
// scanner, not auto-gain).
//
// Randomness: splitmix64 (S. Vigna, public domain), one draw per pixel for the scatterer (its
// presence, amplitude and, with randomPhase, phase from separate bits) and two for the noise,
// in raster order, so a frame depends only on its seed and inputs. Not std:: distributions:
// their output differs between standard libraries.
#include "phantom/bmode.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace contessa::phantom {
namespace {

constexpr double kSoundSpeedMmPerUs = 1.54;  // soft tissue, 1540 m/s
constexpr double kLn10Over20 = std::numbers::ln10 / 20.0;
constexpr double kTapsPerSigma = 3.0;          // kernels cut at 3 sigma (< 1.2 % of the peak)
constexpr float kUnit24 = 1.0F / 16777216.0F;  // 2^-24
constexpr float kTurnPer16Bits = 2.0F * std::numbers::pi_v<float> / 65536.0F;

double dbToAmplitude(double db) { return std::exp(kLn10Over20 * db); }

// splitmix64: a 64-bit state stepped by a Weyl sequence and finalised by a bijective mixer.
// Passes BigCrush; plenty for speckle, and trivially reproducible.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // About N(0, 1): the sum of four 16-bit uniforms (Irwin-Hall, n = 4), centred and scaled to
  // unit variance. Tails end at +-3.46 sigma, which electronic noise never needs.
  float gaussian() {
    const std::uint64_t bits = next();
    const auto sum = static_cast<float>((bits & 0xFFFFU) + ((bits >> 16) & 0xFFFFU) +
                                        ((bits >> 32) & 0xFFFFU) + (bits >> 48));
    constexpr float kScale = 1.7320508F / 65536.0F;  // sqrt(3) / 2^16 (variance of U(0,1) is 1/12)
    return (sum - 2.0F * 65536.0F) * kScale;
  }

 private:
  std::uint64_t state_;
};

// Sampled Gaussian of peak 1 and the given sigma (pixels), cut at kTapsPerSigma sigma.
void gaussianTaps(double sigmaPx, std::vector<float>& taps) {
  const int radius = std::max(1, static_cast<int>(std::ceil(kTapsPerSigma * sigmaPx)));
  taps.resize(static_cast<std::size_t>(2 * radius + 1));
  for (int j = -radius; j <= radius; ++j) {
    const double t = j / sigmaPx;
    taps[static_cast<std::size_t>(j + radius)] = static_cast<float>(std::exp(-0.5 * t * t));
  }
}

double sumOf(const std::vector<float>& taps, bool squared) {
  double s = 0.0;
  for (const float t : taps) s += squared ? static_cast<double>(t) * t : t;
  return s;
}

}  // namespace

std::string_view checkBModeOptions(const BModeOptions& o) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto finite = [](double v) { return std::isfinite(v); };
  auto fraction = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  if (!positive(o.centreFrequencyMHz)) return "centreFrequencyMHz: must be finite and > 0";
  if (!positive(o.axialSigmaMm)) return "axialSigmaMm: must be finite and > 0";
  if (!positive(o.lateralSigmaMm)) return "lateralSigmaMm: must be finite and > 0";
  if (!fraction(o.tissueDensity) || o.tissueDensity == 0.0)
    return "tissueDensity: must be in (0, 1]";
  if (!fraction(o.organDensity)) return "organDensity: must be in [0, 1]";
  if (!finite(o.organEchogenicityDb)) return "organEchogenicityDb: must be finite";
  if (!finite(o.capsuleEchogenicityDb)) return "capsuleEchogenicityDb: must be finite";
  if (!finite(o.capsuleThicknessMm) || o.capsuleThicknessMm < 0.0) {
    return "capsuleThicknessMm: must be finite and >= 0";
  }
  if (!finite(o.specularDb)) return "specularDb: must be finite";
  if (!finite(o.shadowDb) || o.shadowDb < 0.0) return "shadowDb: must be finite and >= 0";
  if (!finite(o.attenuationDbPerCmMHz) || o.attenuationDbPerCmMHz < 0.0) {
    return "attenuationDbPerCmMHz: must be finite and >= 0";
  }
  if (!fraction(o.tgcFraction)) return "tgcFraction: must be in [0, 1]";
  if (!finite(o.noiseDb)) return "noiseDb: must be finite";
  if (!positive(o.dynamicRangeDb)) return "dynamicRangeDb: must be finite and > 0";
  if (!finite(o.backgroundGray)) return "backgroundGray: must be finite";
  return {};
}

void BModeRenderer::render(const BModeOptions& o, std::span<const float> dist, int width,
                           int height, double pixelMm, std::uint64_t seed,
                           std::span<std::uint8_t> out) {
  assert(checkBModeOptions(o).empty());
  assert(width > 0 && height > 0 && pixelMm > 0.0);
  const auto w = static_cast<std::size_t>(width);
  const auto h = static_cast<std::size_t>(height);
  const std::size_t n = w * h;
  assert(dist.size() == n && out.size() == n);
  amplitude_.resize(n);
  lateral_.resize(n);
  const bool isBaseband = o.randomPhase;
  amplitudeIm_.resize(isBaseband ? n : 0);
  lateralIm_.resize(isBaseband ? n : 0);
  inPhase_.resize(n);
  quadrature_.resize(n);
  transmission_.assign(w, 1.0F);

  // ---- point-spread function and the levels derived from it ----
  gaussianTaps(o.lateralSigmaMm / pixelMm, lateralTaps_);
  gaussianTaps(o.axialSigmaMm / pixelMm, axialCosTaps_);
  axialSinTaps_.resize(axialCosTaps_.size());
  const double wavelengthMm = kSoundSpeedMmPerUs / o.centreFrequencyMHz;
  const int axialRadius = static_cast<int>(axialCosTaps_.size() / 2);
  for (int j = -axialRadius; j <= axialRadius; ++j) {
    // Two-way path: an echo from depth y has travelled 2y, so the phase is 2 k y.
    const double phase = 2.0 * (2.0 * std::numbers::pi / wavelengthMm) * j * pixelMm;
    const auto t = static_cast<std::size_t>(j + axialRadius);
    const double g = axialCosTaps_[t];
    axialCosTaps_[t] = static_cast<float>(isBaseband ? g : g * std::cos(phase));
    axialSinTaps_[t] = static_cast<float>(isBaseband ? 0.0 : g * std::sin(phase));
  }
  const int lateralRadius = static_cast<int>(lateralTaps_.size() / 2);
  // |cos|^2 + |sin|^2 = g^2, so the complex kernel's energy is that of its envelope.
  const double axialEnergy = sumOf(axialCosTaps_, true) + sumOf(axialSinTaps_, true);
  // Scatterer amplitudes are U(-1, 1): E[a^2] = 1/3.
  const double referenceEnvelope =
      std::sqrt(o.tissueDensity / 3.0 * sumOf(lateralTaps_, true) * axialEnergy);
  // A beam-facing interface carries amplitude 1 per column (the tent weights below sum to 1
  // across it); laterally it sums the whole beam profile, axially only the peak tap.
  const auto specularGain = static_cast<float>(referenceEnvelope * dbToAmplitude(o.specularDb) /
                                               sumOf(lateralTaps_, false));

  // ---- scatterers, specular reflectors and shadows, row by row from the skin ----
  const auto organAmplitude = static_cast<float>(dbToAmplitude(o.organEchogenicityDb));
  const auto capsuleAmplitude = static_cast<float>(dbToAmplitude(o.capsuleEchogenicityDb));
  const auto tissueDensity = static_cast<float>(o.tissueDensity);
  const auto organDensity = static_cast<float>(o.organDensity);
  const auto capsuleMm = static_cast<float>(o.capsuleThicknessMm);
  const auto pixel = static_cast<float>(pixelMm);
  const auto shadowLn = static_cast<float>(kLn10Over20 * o.shadowDb);
  const auto twoPiPerWavelength = static_cast<float>(2.0 * std::numbers::pi / wavelengthMm);
  SplitMix64 rng(seed);
  for (std::size_t r = 0; r < h; ++r) {
    for (std::size_t c = 0; c < w; ++c) {
      const std::size_t i = r * w + c;
      const float d = dist[i];
      const std::uint64_t bits = rng.next();  // drawn for every pixel: the pattern is stable
      float density = tissueDensity;
      float scale = 1.0F;
      if (d < 0.0F) {
        density = organDensity;
        scale = organAmplitude;
      } else if (d < capsuleMm) {
        scale = capsuleAmplitude;
      }
      const float u = static_cast<float>(bits >> 40) * kUnit24;
      const float v = static_cast<float>((bits >> 16) & 0xFFFFFFU) * (2.0F * kUnit24) - 1.0F;
      float a = u < density ? scale * v : 0.0F;
      float& transmission = transmission_[c];
      a *= transmission;
      float b = 0.0F;  // baseband: the quadrature part, from the scatterer's depth in its pixel
      if (isBaseband) {
        const float phase = static_cast<float>(bits & 0xFFFFU) * kTurnPer16Bits;
        b = a * std::sin(phase);
        a *= std::cos(phase);
      }
      const float ad = std::fabs(d);
      if (ad < pixel) {
        // The surface: the unit normal from central differences of the map (one-sided at the
        // image border), |n . beam| = |n_y| with the beam along +y.
        const std::size_t cl = c > 0 ? c - 1 : c, cr = c + 1 < w ? c + 1 : c;
        const std::size_t ru = r > 0 ? r - 1 : r, rd = r + 1 < h ? r + 1 : r;
        const float gx = (dist[r * w + cr] - dist[r * w + cl]) / static_cast<float>(cr - cl);
        const float gy = (dist[rd * w + c] - dist[ru * w + c]) / static_cast<float>(rd - ru);
        const float norm = std::sqrt(gx * gx + gy * gy);
        const float facing = norm > 0.0F ? std::fabs(gy) / norm : 0.0F;
        const float weight = 1.0F - ad / pixel;  // tent across the surface: sums to ~1 per column
        const float echo = transmission * specularGain * weight * facing;
        if (isBaseband) {
          // The phase of the surface point's depth (the pixel moved along the normal onto the
          // surface), so the tent's two pixels add in phase and a tilted interface's echo turns
          // from column to column.
          const float depth = static_cast<float>(r) * pixel - d * (norm > 0.0F ? gy / norm : 0.0F);
          const float phase = 2.0F * twoPiPerWavelength * depth;
          a += echo * std::cos(phase);
          b += echo * std::sin(phase);
        } else {
          a += echo;
        }
        transmission *= std::exp(-shadowLn * weight * facing * facing);
      }
      amplitude_[i] = a;
      if (isBaseband) amplitudeIm_[i] = b;
    }
  }

  // ---- lateral PSF (zero outside the image: no scatterers there) ----
  const auto blurRows = [&](const std::vector<float>& from, std::vector<float>& to) {
    std::fill(to.begin(), to.end(), 0.0F);
    for (std::size_t r = 0; r < h; ++r) {
      const float* in = from.data() + r * w;
      float* blurred = to.data() + r * w;
      for (int j = -lateralRadius; j <= lateralRadius; ++j) {
        const float tap = lateralTaps_[static_cast<std::size_t>(j + lateralRadius)];
        const int lo = std::max(0, -j), hi = std::min(width, width - j);
        for (int c = lo; c < hi; ++c) blurred[c] += tap * in[c + j];
      }
    }
  };
  blurRows(amplitude_, lateral_);
  if (isBaseband) blurRows(amplitudeIm_, lateralIm_);

  // ---- axial PSF, complex: I and Q ----
  std::fill(inPhase_.begin(), inPhase_.end(), 0.0F);
  std::fill(quadrature_.begin(), quadrature_.end(), 0.0F);
  for (int r = 0; r < height; ++r) {
    float* iOut = inPhase_.data() + static_cast<std::size_t>(r) * w;
    float* qOut = quadrature_.data() + static_cast<std::size_t>(r) * w;
    const int lo = std::max(-axialRadius, -r), hi = std::min(axialRadius, height - 1 - r);
    for (int j = lo; j <= hi; ++j) {
      const auto t = static_cast<std::size_t>(j + axialRadius);
      const float ct = axialCosTaps_[t], st = axialSinTaps_[t];
      const float* in = lateral_.data() + static_cast<std::size_t>(r + j) * w;
      if (isBaseband) {  // a real kernel (st = 0) on both parts
        const float* inIm = lateralIm_.data() + static_cast<std::size_t>(r + j) * w;
        for (std::size_t c = 0; c < w; ++c) {
          iOut[c] += ct * in[c];
          qOut[c] += ct * inIm[c];
        }
        continue;
      }
      for (std::size_t c = 0; c < w; ++c) {
        iOut[c] += ct * in[c];
        qOut[c] += st * in[c];
      }
    }
  }

  // ---- attenuation, noise, TGC, envelope, log compression ----
  const auto noiseSigma =
      static_cast<float>(referenceEnvelope * dbToAmplitude(o.noiseDb) / std::numbers::sqrt2);
  const double grayPerDb = 255.0 / o.dynamicRangeDb;
  // gray = background + grayPerDb * 10 log10(power / reference^2)
  const auto grayPerLn = static_cast<float>(grayPerDb * 10.0 / std::numbers::ln10);
  const auto grayOffset = static_cast<float>(
      o.backgroundGray - grayPerDb * 10.0 * std::log10(referenceEnvelope * referenceEnvelope));
  constexpr float kTinyPower = 1e-30F;
  for (std::size_t r = 0; r < h; ++r) {
    const double depthCm = static_cast<double>(r) * pixelMm / 10.0;
    const double lossDb = 2.0 * o.attenuationDbPerCmMHz * o.centreFrequencyMHz * depthCm;
    const auto attenuation = static_cast<float>(dbToAmplitude(-lossDb));
    const auto tgcPower = static_cast<float>(dbToAmplitude(2.0 * o.tgcFraction * lossDb));
    for (std::size_t c = 0; c < w; ++c) {
      const std::size_t i = r * w + c;
      const float re = inPhase_[i] * attenuation + noiseSigma * rng.gaussian();
      const float im = quadrature_[i] * attenuation + noiseSigma * rng.gaussian();
      const float power = (re * re + im * im) * tgcPower + kTinyPower;
      const float gray = grayOffset + grayPerLn * std::log(power);
      out[i] = static_cast<std::uint8_t>(std::clamp(std::lround(gray), 0L, 255L));
    }
  }
}

}  // namespace contessa::phantom
