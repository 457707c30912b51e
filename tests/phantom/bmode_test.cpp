#include <doctest/doctest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "phantom/bmode.hpp"

using contessa::phantom::BModeOptions;
using contessa::phantom::BModeRenderer;
using contessa::phantom::checkBModeOptions;

namespace {

constexpr int kSide = 200;
constexpr double kPixelMm = 0.2;

// A signed distance map from a function of the pixel centre's (x, y) in mm.
template <class F>
std::vector<float> mapOf(F&& distanceMm) {
  std::vector<float> d(static_cast<std::size_t>(kSide * kSide));
  for (int r = 0; r < kSide; ++r) {
    for (int c = 0; c < kSide; ++c) {
      d[static_cast<std::size_t>(r * kSide + c)] =
          static_cast<float>(distanceMm(c * kPixelMm, r * kPixelMm));
    }
  }
  return d;
}

// No tissue contrast, capsule, attenuation or noise: one effect at a time is switched back on.
BModeOptions plainOptions() {
  BModeOptions o;
  o.organDensity = o.tissueDensity;
  o.organEchogenicityDb = 0.0;
  o.capsuleThicknessMm = 0.0;
  o.specularDb = -200.0;
  o.shadowDb = 0.0;
  o.attenuationDbPerCmMHz = 0.0;
  o.noiseDb = -200.0;
  return o;
}

std::vector<std::uint8_t> render(const BModeOptions& o, const std::vector<float>& map,
                                 std::uint64_t seed = 5) {
  std::vector<std::uint8_t> out(map.size());
  BModeRenderer renderer;
  renderer.render(o, map, kSide, kSide, kPixelMm, seed, out);
  return out;
}

double meanGray(const std::vector<std::uint8_t>& img, int r0, int r1, int c0, int c1) {
  double s = 0.0;
  int n = 0;
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) {
      s += img[static_cast<std::size_t>(r * kSide + c)];
      ++n;
    }
  }
  return s / n;
}

// The gray level of the mean power of a region: speckle's log-domain mean sits ~2.5 dB below
// its rms, so levels are compared in the power domain.
double rmsGray(const std::vector<std::uint8_t>& img, const BModeOptions& o, int r0, int r1) {
  const double dbPerGray = o.dynamicRangeDb / 255.0;
  double s = 0.0;
  int n = 0;
  for (int r = r0; r < r1; ++r) {
    for (int c = 20; c < kSide - 20; ++c) {
      s += std::pow(10.0, img[static_cast<std::size_t>(r * kSide + c)] * dbPerGray / 10.0);
      ++n;
    }
  }
  return 10.0 * std::log10(s / n) / dbPerGray;
}

// Standard deviation of the gray levels over rows r0..r1 and columns 20..side-20.
double grayStd(const std::vector<std::uint8_t>& img, int r0, int r1) {
  double s = 0.0, s2 = 0.0;
  int n = 0;
  for (int r = r0; r < r1; ++r) {
    for (int c = 20; c < kSide - 20; ++c) {
      const double g = img[static_cast<std::size_t>(r * kSide + c)];
      s += g;
      s2 += g * g;
      ++n;
    }
  }
  const double mean = s / n;
  return std::sqrt(s2 / n - mean * mean);
}

}  // namespace

TEST_SUITE("phantom") {
  TEST_CASE("Background speckle has its rms at the stated gray level") {
    // Tolerance 3 gray levels (0.6 dB): the mean power of ~25000 pixels of speckle, whose grain
    // (~15 pixels) leaves ~1700 independent samples: ~2.4 % of power, 0.1 dB; clamping adds less.
    BModeOptions o = plainOptions();
    const auto img = render(o, mapOf([](double, double) { return 100.0; }));
    CHECK(rmsGray(img, o, 20, kSide - 20) ==
          doctest::Approx(o.backgroundGray).epsilon(3.0 / 128.0));
  }

  TEST_CASE("Random phases make speckle and echoes independent of the carrier's aliasing") {
    // Fully developed speckle (a circular complex Gaussian field) has an exponential intensity,
    // whose log has a standard deviation of 5.57 dB: 28.4 gray levels at 50 dB over 255.
    BModeOptions o = plainOptions();
    o.specularDb = 14.0;
    const auto tissue = mapOf([](double, double) { return 100.0; });
    const auto flat =
        mapOf([](double, double y) { return y - 20.1; });  // an interface at row 100.5
    const double developed = 5.57 * 255.0 / o.dynamicRangeDb;
    const auto echoAt = [&](double mhz, bool random) {
      o.centreFrequencyMHz = mhz;
      o.randomPhase = random;
      return meanGray(render(o, flat), 99, 103, 20, kSide - 20);
    };
    o.randomPhase = true;
    for (const double mhz : {5.0, 6.5, 8.0, 10.0}) {
      o.centreFrequencyMHz = mhz;
      const double sd = grayStd(render(o, tissue), 20, kSide - 20);
      CHECK(sd == doctest::Approx(developed).epsilon(0.08));
      // The mean power, which every dB knob is relative to, is that of the grid model.
      CHECK(rmsGray(render(o, tissue), o, 20, kSide - 20) ==
            doctest::Approx(o.backgroundGray).epsilon(3.0 / 128.0));
    }
    // A flat interface between two pixel rows: the grid model's two tent pixels echo with the
    // carrier's phase step between rows (0.69 turns at 6.5 MHz, 0.08 at 8 MHz), so the echo's
    // strength swings with the frequency's aliasing; with random phases both take the surface's
    // depth and add in phase at every frequency.
    const double grid65 = echoAt(6.5, false), grid8 = echoAt(8.0, false);
    const double random65 = echoAt(6.5, true), random8 = echoAt(8.0, true),
                 random10 = echoAt(10.0, true);
    MESSAGE("echo: grid 6.5 / 8 MHz ", grid65, " / ", grid8, "; random 6.5 / 8 / 10 MHz ", random65,
            " / ", random8, " / ", random10);
    CHECK(grid8 > grid65 + 10.0);
    // (Within 5 gray levels: the echo sums with the speckle behind it, whose phases against
    // the echo's change with the frequency.)
    CHECK(random8 == doctest::Approx(random65).epsilon(5.0 / random65));
    CHECK(random10 == doctest::Approx(random65).epsilon(5.0 / random65));
  }

  TEST_CASE("With random phases a tilted interface's echo interferes along it") {
    // A flat interface facing the beam adds in phase along it; one tilted by 0.3 (17 degrees)
    // turns its echo's phase by 2 k x 0.3 x 0.2 mm = 3.2 rad a column at 6.5 MHz, so the lateral
    // PSF sums columns of differing phase and the echo fades more than |n . beam| alone says.
    BModeOptions o = plainOptions();
    o.specularDb = 14.0;
    o.randomPhase = true;
    const auto flat = render(o, mapOf([](double, double y) { return y - 20.1; }));
    const double slope = 0.3, norm = std::sqrt(1.0 + slope * slope);
    const auto tilted = render(
        o, mapOf([&](double x, double y) { return (y - 20.1 - slope * (x - 20.0)) / norm; }));
    // The echo's row band, both interfaces crossing row 100 at x = 20 mm (column 100).
    const double flatEcho = meanGray(flat, 98, 103, 90, 110);
    const double tiltedEcho = meanGray(tilted, 98, 103, 95, 105);
    MESSAGE("flat ", flatEcho, ", tilted ", tiltedEcho);
    CHECK(flatEcho > tiltedEcho + 10.0);
  }

  TEST_CASE("A beam-facing interface echoes brighter than one along the beam") {
    BModeOptions o = plainOptions();
    o.specularDb = 14.0;
    // The surface of a disc of radius 12 mm: the top and bottom face the beam, the sides not.
    const auto img =
        render(o, mapOf([](double x, double y) { return std::hypot(x - 20.0, y - 20.0) - 12.0; }));
    const double top = meanGray(img, 38, 42, 90, 110);   // y = 8 mm: the top of the disc
    const double side = meanGray(img, 90, 110, 38, 42);  // x = 8 mm: its left side
    MESSAGE("top ", top, ", side ", side);
    // 14 dB is 71 gray levels at 50 dB; require half of that, the peak being blurred by the band.
    CHECK(top - side >= 35.0);
  }

  TEST_CASE("Shadowing darkens the tissue below a beam-facing interface by shadowDb") {
    // A horizontal interface at y = 10 mm; the same scatterers with and without shadowing, so
    // their ratio is exactly the transmission: 6 dB = 30.6 gray levels, within 2 (clamping).
    BModeOptions o = plainOptions();
    const auto map = mapOf([](double, double y) { return y - 10.1; });
    const auto clear = render(o, map);
    o.shadowDb = 6.0;
    const auto shadowed = render(o, map);
    const double above = meanGray(clear, 10, 40, 0, kSide) - meanGray(shadowed, 10, 40, 0, kSide);
    const double below = meanGray(clear, 70, 190, 0, kSide) - meanGray(shadowed, 70, 190, 0, kSide);
    CHECK(above == doctest::Approx(0.0));
    CHECK(below == doctest::Approx(6.0 * 255.0 / 50.0).epsilon(2.0 / 30.6));
  }

  TEST_CASE("Time-gain compensation makes up its share of the depth loss") {
    BModeOptions o = plainOptions();
    o.attenuationDbPerCmMHz = 0.5;
    const auto map = mapOf([](double, double) { return 100.0; });
    // Bands 20-40 and 160-180 rows: 2.8 cm apart; two-way loss 2 x 0.5 x 6.5 x 2.8 = 18.2 dB.
    const double lossDb = 2.0 * 0.5 * o.centreFrequencyMHz * 140.0 * kPixelMm / 10.0;
    SUBCASE("full compensation leaves no trend") {
      o.tgcFraction = 1.0;
      const auto img = render(o, map);
      CHECK(std::fabs(rmsGray(img, o, 20, 40) - rmsGray(img, o, 160, 180)) <= 3.0);
    }
    SUBCASE("partial compensation leaves (1 - fraction) of the loss") {
      o.tgcFraction = 0.6;
      const auto img = render(o, map);
      const double residualGray = 0.4 * lossDb * 255.0 / o.dynamicRangeDb;  // 37 levels
      CHECK(rmsGray(img, o, 20, 40) - rmsGray(img, o, 160, 180) ==
            doctest::Approx(residualGray).epsilon(5.0 / residualGray));
    }
  }

  TEST_CASE("Electronic noise grows with depth under the time-gain compensation") {
    // Tissue only in the upper half; the lower half is an echo-free cyst (no scatterers), where
    // what shows is the noise, amplified by the TGC with depth.
    BModeOptions o = plainOptions();
    o.organDensity = 0.0;
    o.attenuationDbPerCmMHz = 0.5;
    o.tgcFraction = 1.0;
    o.noiseDb = -35.0;  // the TGC's 15.6 dB at row 120 and 23.4 dB at row 180 lift it into view
    const auto img = render(o, mapOf([](double, double y) { return 20.0 - y; }));
    CHECK(meanGray(img, 170, 190, 20, 180) > meanGray(img, 110, 130, 20, 180) + 10.0);
    CHECK(meanGray(img, 20, 80, 20, 180) > meanGray(img, 110, 130, 20, 180) + 50.0);
  }

  TEST_CASE("A renderer reused across sizes and seeds gives the bytes of a fresh one") {
    const BModeOptions o;
    const auto disc =
        mapOf([](double x, double y) { return std::hypot(x - 20.0, y - 20.0) - 10.0; });
    BModeRenderer reused;
    std::vector<std::uint8_t> small(64 * 48);
    reused.render(o, std::vector<float>(small.size(), -1.0F), 64, 48, 0.3, 99, small);
    std::vector<std::uint8_t> again(disc.size());
    reused.render(o, disc, kSide, kSide, kPixelMm, 5, again);
    CHECK(again == render(o, disc, 5));
    CHECK(again != render(o, disc, 6));
  }

  TEST_CASE("Image-model options out of range are named") {
    CHECK(checkBModeOptions(BModeOptions{}).empty());
    BModeOptions o;
    o.dynamicRangeDb = 0.0;
    CHECK(checkBModeOptions(o).find("dynamicRangeDb") == 0);
    o = BModeOptions{};
    o.organDensity = 1.5;
    CHECK(checkBModeOptions(o).find("organDensity") == 0);
    o = BModeOptions{};
    o.shadowDb = -1.0;
    CHECK(checkBModeOptions(o).find("shadowDb") == 0);
  }

}  // TEST_SUITE
