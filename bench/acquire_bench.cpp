// contessa_bench_acquire: the input side, Release, one thread — reading PLUS sequence files
// (raw and zlib), recording (raw and compressed, per frame), phantom frames; then phantom
// sweeps through segmentation and reconstruction against their ground truth (six speckle draws
// per setting), at the default
// image settings and at harder ones (per-slice Dice, surface Hausdorff, volume).
// Ratios against the frame rate a probe delivers are what matter (30 frames/s = 33 ms).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "acquire/sequence_reader.hpp"
#include "acquire/sequence_writer.hpp"
#include "phantom/phantom.hpp"
#include "recon/hausdorff.hpp"
#include "recon/metrics.hpp"
#include "recon/region_overlap.hpp"
#include "recon/segment.hpp"
#include "recon/segment_refine.hpp"
#include "recon/segment_sweep.hpp"
#include "recon/slice_median.hpp"
#include "recon/surface_builder.hpp"

using namespace contessa;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void readBench(const std::string& path, int repeats) {
  double best = 1e300;
  std::uint64_t frames = 0, bytes = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    auto reader = acquire::SequenceReader::open(path);
    if (!reader) {
      std::printf("  %s: %s\n", path.c_str(), reader.error().message.c_str());
      return;
    }
    acquire::Frame f;
    frames = 0;
    while (auto got = reader->next(f)) {
      if (!*got) break;
      ++frames;
      bytes = f.pixels.size();
    }
    best = std::min(best, msSince(t0));
  }
  std::printf("  read %-60s %4llu frames %4llu KiB each: %7.3f ms/frame (best of %d)\n",
              std::filesystem::path(path).filename().string().c_str(),
              static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(bytes / 1024),
              best / static_cast<double>(std::max<std::uint64_t>(frames, 1)), repeats);
}

struct Variant {
  const char* name;
  void (*apply)(phantom::BModeOptions&);
};

constexpr Variant kVariants[] = {
    {"default", [](phantom::BModeOptions&) {}},
    {"low contrast (-1.5 dB)", [](phantom::BModeOptions& b) { b.organEchogenicityDb = -1.5; }},
    {"bright organ (+3 dB)", [](phantom::BModeOptions& b) { b.organEchogenicityDb = 3.0; }},
    {"no capsule", [](phantom::BModeOptions& b) { b.capsuleEchogenicityDb = 0.0; }},
    {"no capsule, no shadows",
     [](phantom::BModeOptions& b) {
       b.capsuleEchogenicityDb = 0.0;
       b.shadowDb = 0.0;
     }},
    {"no capsule, weak specular",
     [](phantom::BModeOptions& b) {
       b.capsuleEchogenicityDb = 0.0;
       b.specularDb = 4.0;
     }},
    {"low gain (gray 80)", [](phantom::BModeOptions& b) { b.backgroundGray = 80.0; }},
    {"high gain (gray 180)", [](phantom::BModeOptions& b) { b.backgroundGray = 180.0; }},
    {"coarse PSF (0.4/0.9 mm)",
     [](phantom::BModeOptions& b) {
       b.axialSigmaMm = 0.4;
       b.lateralSigmaMm = 0.9;
     }},
    {"noisy (-25 dB, full TGC)",
     [](phantom::BModeOptions& b) {
       b.noiseDb = -25.0;
       b.tgcFraction = 1.0;
     }},
    {"dense scatterers",
     [](phantom::BModeOptions& b) {
       b.organDensity = 0.6;
       b.tissueDensity = 0.9;
     }},
    {"8 MHz", [](phantom::BModeOptions& b) { b.centreFrequencyMHz = 8.0; }},
    // The baseband model (BModeOptions::randomPhase): no carrier aliasing on the pixel grid.
    {"random phase", [](phantom::BModeOptions& b) { b.randomPhase = true; }},
    {"random phase, 8 MHz",
     [](phantom::BModeOptions& b) {
       b.randomPhase = true;
       b.centreFrequencyMHz = 8.0;
     }},
    {"random phase, low contrast",
     [](phantom::BModeOptions& b) {
       b.randomPhase = true;
       b.organEchogenicityDb = -1.5;
     }},
    {"random phase, no capsule",
     [](phantom::BModeOptions& b) {
       b.randomPhase = true;
       b.capsuleEchogenicityDb = 0.0;
     }},
    // Higher contrast than the default's -3 dB: the boundary's gray moves towards the bright
    // side (SegmentOptions::edgeLevelRangeDb).
    {"dark organ (-10 dB)", [](phantom::BModeOptions& b) { b.organEchogenicityDb = -10.0; }},
    {"dark organ (-20 dB)", [](phantom::BModeOptions& b) { b.organEchogenicityDb = -20.0; }},
    {"random phase, dark (-10 dB)",
     [](phantom::BModeOptions& b) {
       b.randomPhase = true;
       b.organEchogenicityDb = -10.0;
     }},
    // Speckle contrast alone: no capsule, no specular echoes, no shadows (a simulator that
    // models scatterers only).
    {"speckle contrast only",
     [](phantom::BModeOptions& b) {
       b.capsuleEchogenicityDb = 0.0;
       b.specularDb = -80.0;
       b.shadowDb = 0.0;
     }},
    // The same with a dark organ: no bright rim, so the edge level is not applied
    // (SegmentOptions::edgeLevelRimDb).
    {"speckle only, dark (-10 dB)",
     [](phantom::BModeOptions& b) {
       b.capsuleEchogenicityDb = 0.0;
       b.specularDb = -80.0;
       b.shadowDb = 0.0;
       b.organEchogenicityDb = -10.0;
     }},
};

// The segmentation's options for every sweep (--edge-level-db sets edgeLevelRangeDb: 0 runs
// the second pass without the edge level, side by side with the default in another run;
// --edge-level-rim-db sets edgeLevelRimDb: 0 applies the level whatever the rim).
recon::SegmentOptions gSegmentOptions;

// The sweeps' pixel size (--pixel-mm; mm): frames of the same 70.4 x 57.6 mm field, 352 x 288
// pixels at the default 0.2 mm.
double gPixelMm = 0.2;
int sweepWidth() { return static_cast<int>(std::lround(352.0 * 0.2 / gPixelMm)); }
int sweepHeight() { return static_cast<int>(std::lround(288.0 * 0.2 / gPixelMm)); }

// Per-slice Dice (mean over frames), the surface's Hausdorff distance to the surface built
// from the true contours and its volume error against that one.
struct Scores {
  double dice = 0.0;
  double hausdorffMm = 99.0;
  double volumePct = -100.0;
};

struct SweepResult {
  Scores refined;   // as contessa segment writes it: with refineSweep's second pass
  Scores filtered;  // the same segmentation with the median across slices only
  double msPerFrame = 0.0;
};

// `perFrame` (one slice per frame) scored against `truth` (the same frames) and `truthMesh`
// (no surface scores without it).
Scores score(const std::vector<recon::SliceContours>& perFrame, const recon::ContourStack& truth,
             const recon::StripMesh* truthMesh) {
  Scores r;
  recon::ContourStack got;
  double diceSum = 0.0;
  for (std::size_t k = 0; k < perFrame.size(); ++k) {
    diceSum += recon::regionOverlap(perFrame[k], truth.slices[k], 0.5).dice;
    if (!perFrame[k].contours.empty()) got.slices.push_back(perFrame[k]);
  }
  r.dice = perFrame.empty() ? 0.0 : diceSum / static_cast<double>(perFrame.size());
  auto mg = recon::reconstruct(got, {});
  if (mg && truthMesh != nullptr) {
    r.hausdorffMm = recon::surfaceDistance(*mg, *truthMesh, 0.3).hausdorff;
    const double vt = recon::computeMeshStats(*truthMesh).volumeMl;
    r.volumePct = vt > 0 ? 100.0 * (recon::computeMeshStats(*mg).volumeMl / vt - 1.0) : 0.0;
  }
  return r;
}

// A phantom sweep through segment() and the surface builder, against the truth.
SweepResult sweep(const char* shape, const Variant& v, std::uint64_t seed) {
  SweepResult r;
  phantom::PhantomOptions o;
  o.shape = shape;
  o.width = sweepWidth();
  o.height = sweepHeight();
  o.pixelMm = gPixelMm;
  o.seed = seed;
  v.apply(o.bmode);
  auto src = phantom::PhantomSource::open(o);
  auto seg = recon::Segmenter::create(gSegmentOptions);
  if (!src || !seg) return r;
  // As contessa segment: the sweep's first slices (and frames missed before them) come back
  // revised later.
  recon::SweepSegmenter sweeper(std::move(*seg));
  std::vector<recon::SliceContours> perFrame;
  std::vector<recon::KeptFrame> frames;  // for the second pass
  recon::SweepRevision revision;
  double segMs = 0.0;
  acquire::Frame f;
  recon::SliceContours s;
  while (src->next(f).value_or(false)) {
    const auto t0 = Clock::now();
    const bool isOk = sweeper.next(f.view(), f.pose, s, revision).has_value();
    segMs += msSince(t0);
    if (!isOk) break;
    recon::placeRevision(revision, perFrame);  // fits: the frames were all kept
    perFrame.push_back(s);
    frames.emplace_back();
    recon::keepFrame(f.view(), f.pose, frames.back());
  }
  sweeper.finish(revision);
  recon::placeRevision(revision, perFrame);
  const std::size_t n = perFrame.size();
  const recon::ContourStack& truth = src->truth();
  if (truth.slices.size() < n) return r;
  recon::ContourStack truthSlices;  // the true contours' slices that have any
  for (const recon::SliceContours& t : truth.slices) {
    if (!t.contours.empty()) truthSlices.slices.push_back(t);
  }
  const auto truthMesh = recon::reconstruct(truthSlices, {});
  const recon::StripMesh* truthSurface = truthMesh ? &*truthMesh : nullptr;
  // Without the second pass: the median across slices of each part (with its branches).
  std::vector<recon::SliceContours> filtered = perFrame;
  recon::medianAcrossSlices(filtered);
  r.filtered = score(filtered, truth, truthSurface);
  // As contessa segment: the median, each frame segmented again around it, the median again.
  const auto m0 = Clock::now();
  if (auto e = recon::refineSweep(sweeper.segmenter(), frames, perFrame); !e) {
    std::fprintf(stderr, "  %s seed %llu: %s\n", shape, static_cast<unsigned long long>(seed),
                 e.error().message.c_str());
    return r;
  }
  segMs += msSince(m0);
  r.refined = score(perFrame, truth, truthSurface);
  r.msPerFrame = n ? segMs / static_cast<double>(n) : 0.0;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// Issue 4's target for a row: mean per-slice Dice >= 0.92, median surface Hausdorff distance
// <= 1.5 mm, median volume error within 5%.
bool meetsTarget(double dice, double hausdorffMm, double volumePct) {
  return dice >= 0.92 && hausdorffMm <= 1.5 && std::abs(volumePct) <= 5.0;
}

// One setting over several speckle draws (seeds): tuning against one draw overfits. True when
// the row meets issue 4's target (meetsTarget).
bool sweepBench(const char* shape, const Variant& v, std::span<const std::uint64_t> seeds) {
  std::vector<double> dice, haus, vol, hausBefore;
  double diceBefore = 0.0;
  double ms = 0.0;
  std::string perSeed;
  for (const std::uint64_t seed : seeds) {
    const SweepResult r = sweep(shape, v, seed);
    dice.push_back(r.refined.dice);
    haus.push_back(r.refined.hausdorffMm);
    vol.push_back(r.refined.volumePct);
    hausBefore.push_back(r.filtered.hausdorffMm);
    diceBefore += r.filtered.dice;
    ms += r.msPerFrame;
    char buf[48];
    std::snprintf(buf, sizeof buf, " %.2f", r.refined.dice);
    perSeed += buf;
  }
  double mean = 0.0;
  for (const double d : dice) mean += d;
  mean /= static_cast<double>(std::max<std::size_t>(dice.size(), 1));
  const double draws = static_cast<double>(std::max<std::size_t>(seeds.size(), 1));
  std::printf(
      "  %-10s %-26s dice mean %.3f | hausdorff median %6.2f mm | volume median %+6.1f%% | %.2f "
      "ms/frame | dice per draw%s | without the second pass: dice %.3f, hausdorff %.2f mm\n",
      shape, v.name, mean, median(haus), median(vol), ms / draws, perSeed.c_str(),
      diceBefore / draws, median(hausBefore));
  return meetsTarget(mean, median(haus), median(vol));
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 2 : 5;
  const std::string data = std::string(CONTESSA_SOURCE_DIR) + "/../shared/data/";
  std::printf("sequence files (../shared/data):\n");
  readBench(data + "plus-prostate10/Prostate10_video.igs.mhd", repeats);
  readBench(data + "plus-vlcus-stepper/SegmentationTest_VLCUS_RandomStepperMotionData2.igs.mha",
            repeats);

  std::printf("phantom and recording (640x480 frames):\n");
  phantom::PhantomOptions o;
  o.width = 640;
  o.height = 480;
  o.pixelMm = 0.12;
  o.frames = quick ? 10 : 40;
  auto src = phantom::PhantomSource::open(o);
  if (!src) {
    std::printf("  phantom: %s\n", src.error().message.c_str());
    return 1;
  }
  std::vector<acquire::Frame> frames;
  const auto t0 = Clock::now();
  for (acquire::Frame f; src->next(f).value_or(false);) frames.push_back(f);
  std::printf("  phantom prostate frame: %7.3f ms/frame\n",
              msSince(t0) / static_cast<double>(frames.size()));
  const auto dir = std::filesystem::temp_directory_path() / "contessa_bench_acquire";
  std::filesystem::create_directories(dir);
  for (const bool compress : {false, true}) {
    acquire::SequenceWriterOptions wo;
    wo.compress = compress;
    const std::string path = (dir / (compress ? "z.igs.mha" : "r.igs.mha")).string();
    const auto t1 = Clock::now();
    auto w = acquire::SequenceWriter::open(path, o.width, o.height, wo);
    if (!w) return 1;
    const auto t2 = Clock::now();
    for (const acquire::Frame& f : frames) {
      if (!w->append(f)) return 1;
    }
    const double appendMs = msSince(t2) / static_cast<double>(frames.size());
    if (!w->close()) return 1;
    std::printf(
        "  record %-10s append %7.3f ms/frame, whole file with close and join %7.1f ms, %6.2f MB\n",
        compress ? "compressed" : "raw", appendMs, msSince(t1),
        static_cast<double>(std::filesystem::file_size(path)) / 1e6);
    readBench(path, repeats);
  }
  std::filesystem::remove_all(dir);

  // --unseen: the ten draws no rule was tuned on (seeds 1-4 and 11-16) instead; --draws A-B:
  // seeds A..B instead of either; --shape NAME: that shape only; --variant TEXT: the settings
  // whose name holds TEXT only; --pixel-mm X: frames of X mm pixels over the same field;
  // --downsample N: SegmentOptions::downsample (0, automatic, by default).
  bool unseen = false;
  std::vector<std::uint64_t> drawRange;
  const char* onlyShape = nullptr;
  const char* onlyVariant = nullptr;
  for (int i = 1; i < argc; ++i) {
    unseen = unseen || std::strcmp(argv[i], "--unseen") == 0;
    if (std::strcmp(argv[i], "--draws") == 0 && i + 1 < argc) {
      unsigned long long first = 0, last = 0;
      if (std::sscanf(argv[++i], "%llu-%llu", &first, &last) != 2 || first > last ||
          last - first > 1000) {
        std::fprintf(stderr, "contessa_bench_acquire: --draws wants A-B (A <= B), not %s\n",
                     argv[i]);
        return 2;
      }
      for (unsigned long long d = first; d <= last; ++d) drawRange.push_back(d);
    } else if (std::strcmp(argv[i], "--shape") == 0 && i + 1 < argc) {
      onlyShape = argv[++i];
    } else if (std::strcmp(argv[i], "--variant") == 0 && i + 1 < argc) {
      onlyVariant = argv[++i];
    } else if (std::strcmp(argv[i], "--edge-level-db") == 0 && i + 1 < argc)
      gSegmentOptions.edgeLevelRangeDb = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--edge-level-rim-db") == 0 && i + 1 < argc)
      gSegmentOptions.edgeLevelRimDb = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--downsample") == 0 && i + 1 < argc)
      gSegmentOptions.downsample = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--pixel-mm") == 0 && i + 1 < argc) {
      gPixelMm = std::atof(argv[++i]);
      if (!(gPixelMm >= 0.05 && gPixelMm <= 1.0)) {
        std::fprintf(stderr, "contessa_bench_acquire: --pixel-mm wants 0.05..1, not %s\n", argv[i]);
        return 2;
      }
    }
  }
  std::printf(
      "phantom sweeps -> segment -> surface (24 frames %dx%d at %g mm; truth: the same\n"
      "builder on the exact contours; speckle seeds 5..10, 5 with --quick, 1..4 and 11..16 with\n"
      "--unseen):\n",
      sweepWidth(), sweepHeight(), gPixelMm);
  if (gSegmentOptions.downsample != 0) std::printf("(downsample %d)\n", gSegmentOptions.downsample);
  if (auto checked = recon::Segmenter::create(gSegmentOptions); !checked) {
    std::fprintf(stderr, "contessa_bench_acquire: %s\n", checked.error().message.c_str());
    return 2;
  }
  if (gSegmentOptions.edgeLevelRangeDb != recon::SegmentOptions{}.edgeLevelRangeDb)
    std::printf("(edge level: %g dB)\n", gSegmentOptions.edgeLevelRangeDb);
  if (gSegmentOptions.edgeLevelRimDb != recon::SegmentOptions{}.edgeLevelRimDb)
    std::printf("(edge level applied in full from a rim of %g dB)\n",
                gSegmentOptions.edgeLevelRimDb);
  const std::uint64_t seeds[] = {5, 6, 7, 8, 9, 10};
  const std::uint64_t unseenSeeds[] = {1, 2, 3, 4, 11, 12, 13, 14, 15, 16};
  const std::span<const std::uint64_t> used =
      !drawRange.empty() ? std::span<const std::uint64_t>(drawRange)
      : unseen           ? std::span<const std::uint64_t>(unseenSeeds)
                         : std::span<const std::uint64_t>(seeds, quick ? 1 : 6);
  int rows = 0, met = 0;
  for (const char* shape : {"prostate", "tube-split", "torus"}) {
    if (onlyShape != nullptr && std::strcmp(shape, onlyShape) != 0) continue;
    for (const Variant& v : kVariants) {
      if (quick && std::strcmp(v.name, "default") != 0) continue;
      if (onlyVariant != nullptr && std::strstr(v.name, onlyVariant) == nullptr) continue;
      ++rows;
      met += sweepBench(shape, v, used) ? 1 : 0;
    }
  }
  std::printf(
      "rows meeting issue 4's target (Dice mean >= 0.92, Hausdorff median <= 1.5 mm, volume "
      "median within 5%%): %d of %d\n",
      met, rows);
  return 0;
}
