// contessa::phantom — the B-mode image model: one 8-bit ultrasound frame from the signed
// distance map of an organ's cross-section. The phantom source feeds it one map per frame;
// tests can feed it any map (a flat interface, a disc) to check one effect at a time.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace contessa::phantom {

/// Knobs of the image model. Levels in dB are amplitudes (20 log10) relative to the speckle of
/// background tissue (outside the organ) at the skin line. Plain data; the defaults give a
/// slightly hypoechoic organ with a bright capsule, as the prostate looks in TRUS.
struct BModeOptions {
  /// Pulse carrier (MHz); wavelength = 1.54 mm/us / f. Also scales the depth attenuation.
  double centreFrequencyMHz = 6.5;
  /// Gaussian pulse envelope along the beam, sigma (mm; FWHM = 2.355 sigma): axial resolution.
  double axialSigmaMm = 0.25;
  /// Gaussian beam profile across the beam, sigma (mm): lateral resolution.
  double lateralSigmaMm = 0.5;
  /// Fraction of pixels holding a scatterer outside the organ (and in the capsule), (0, 1].
  double tissueDensity = 0.5;
  /// Fraction of pixels holding a scatterer inside the organ (d < 0), [0, 1]; 0 = a cyst.
  double organDensity = 0.35;
  /// Scatterer amplitude inside the organ (dB; < 0 hypoechoic, > 0 hyperechoic).
  double organEchogenicityDb = -3.0;
  /// Scatterer amplitude in the capsule, the band 0 <= d < capsuleThicknessMm outside (dB).
  double capsuleEchogenicityDb = 6.0;
  /// Thickness of the bright capsule just outside the surface (mm); 0 = none.
  double capsuleThicknessMm = 1.0;
  /// Echo of an interface facing the beam (dB); an oblique one scales with |n . beam|.
  double specularDb = 14.0;
  /// Transmission loss crossing an interface facing the beam (dB, >= 0), scaled by
  /// (n . beam)^2: the acoustic shadow that darkens everything below.
  double shadowDb = 3.0;
  /// One-way tissue attenuation (dB per cm per MHz; soft tissue 0.5-0.7), applied two-way.
  double attenuationDbPerCmMHz = 0.5;
  /// Share of the two-way depth loss the time-gain compensation makes up, [0, 1].
  double tgcFraction = 0.8;
  /// Electronic noise (dB; complex Gaussian added before the TGC, so it grows with depth).
  double noiseDb = -45.0;
  /// dB spanned by the gray ramp 0..255 (log compression); larger = flatter, grayer image.
  double dynamicRangeDb = 50.0;
  /// Gray level at which the background speckle's rms shows at the skin line (overall gain).
  double backgroundGray = 128.0;
  /// Where the carrier's phase comes from. false: every scatterer sits at its pixel's centre
  /// and the axial kernel carries the carrier sampled on the pixel grid (phase 4 pi y /
  /// wavelength at the tap's depth y), which aliases where a pixel's two-way phase step is near
  /// a whole turn — 8 MHz at 0.2 mm pixels steps 2.08 turns, so the phases hardly change along
  /// the beam and the speckle and the echoes are those of a near-real signal (the tube's
  /// sections then read 0.3 mm small). true (baseband model, right at any frequency): each
  /// scatterer lies at a random depth within its pixel (a uniform phase from its own random
  /// draw), each specular echo takes the phase of its surface point's depth, and the axial
  /// kernel is the pulse's real envelope; echoes of an interface tilted against the beam then
  /// also interfere from column to column, as they do in a scanner. Costs about 40% more.
  bool randomPhase = false;
};

/// Checks every knob of `options` (finite, in range); returns an empty string when they are
/// valid, else "name: why" for the first bad one. Thread rules: none (pure).
[[nodiscard]] std::string_view checkBModeOptions(const BModeOptions& options);

/// Renders B-mode frames; keeps its scratch buffers between calls, so rendering frames of one
/// size allocates only on the first call. One thread at a time; distinct renderers are
/// independent.
///
/// Method (a convolution model of a linear array with parallel beams along +y, row 0 the
/// skin line): scatterers of random amplitude on the pixel grid, their density and amplitude
/// set by the region (tissue, organ, capsule); coherent specular reflectors on the surface
/// (|d| < 1 pixel) of amplitude proportional to |n . beam| (n the unit normal from the map's
/// gradient); acoustic shadowing (amplitudes below each surface pixel scaled by the product of
/// the transmission losses above it, per column); the separable point-spread function
/// (Gaussian laterally, Gaussian-modulated complex carrier axially: baseband I/Q, so the
/// carrier needn't be resolved by the pixel grid); two-way depth attenuation, complex Gaussian
/// electronic noise, partial time-gain compensation; envelope |I + iQ| and log compression to
/// 8 bits. After J. C. Bamber and R. J. Dickinson, "Ultrasonic B-scanning: a computer
/// simulation", Phys. Med. Biol. 25 (1980), and J. A. Jensen, "A model for the propagation and
/// scattering of ultrasound in tissue", JASA 89 (1991).
class BModeRenderer {
 public:
  BModeRenderer() = default;

  /// Fills `out` (width * height bytes, row-major, stride = width) with one frame.
  /// `signedDistanceMm`: width * height values, row-major, the in-plane signed distance to the
  /// organ's surface at each pixel centre (mm, < 0 inside). It needs to be accurate (about
  /// Euclidean, smooth) only within 2 pixels of the surface; elsewhere only its sign and
  /// whether it exceeds capsuleThicknessMm matter. `pixelMm` is the pixel pitch (square
  /// pixels); `seed` fixes the scatterers and the noise: the same inputs give the same bytes
  /// (with the same compiler and maths library). Preconditions (asserted): options checked by
  /// checkBModeOptions, width and height > 0, spans of width * height, pixelMm > 0.
  /// Cost O(pixels x (PSF taps)); no allocation once the buffers fit.
  void render(const BModeOptions& options, std::span<const float> signedDistanceMm, int width,
              int height, double pixelMm, std::uint64_t seed, std::span<std::uint8_t> out);

 private:
  std::vector<float> amplitude_;     ///< scatterer amplitudes after shadowing
  std::vector<float> lateral_;       ///< after the lateral PSF
  std::vector<float> amplitudeIm_;   ///< randomPhase: their quadrature parts
  std::vector<float> lateralIm_;     ///< ... after the lateral PSF
  std::vector<float> inPhase_;       ///< I after the axial PSF
  std::vector<float> quadrature_;    ///< Q after the axial PSF
  std::vector<float> transmission_;  ///< per column, the running shadow transmission
  std::vector<float> lateralTaps_;
  std::vector<float> axialCosTaps_;
  std::vector<float> axialSinTaps_;
};

}  // namespace contessa::phantom
