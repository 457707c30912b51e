// segment_bench: time per frame of recon::Segmenter on a 640x480 synthetic B-mode frame (one
// OpenCV thread), and its accuracy (Dice) on synthetic frames and on the real ultrasound of
// ../shared/data (hc18-subset, usgra-seg-subset), each reported good or bad.
//
// Usage: contessa_segment_bench [shared-data-dir] [--frames N]
// The data folder defaults to CONTESSA_SOURCE_DIR/../shared/data.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "recon/segment.hpp"
#include "recon/segment_image.hpp"
#include "recon/segment_synthetic.hpp"

using namespace contessa;
using namespace contessa::recon;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

struct Timing {
  double medianMs = 0.0;
  double meanMs = 0.0;
  double maxMs = 0.0;
};

Timing summarize(std::vector<double> ms) {
  Timing t;
  if (ms.empty()) return t;
  std::sort(ms.begin(), ms.end());
  t.medianMs = ms[ms.size() / 2];
  t.meanMs = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  t.maxMs = ms.back();
  return t;
}

bool inEllipse(double c, double r, double cx, double cy, double a, double b) {
  const double x = (c - cx) / a, y = (r - cy) / b;
  return x * x + y * y <= 1.0;
}

// Connected components (4-connected) of mask == label: each a list of pixel indices.
std::vector<std::vector<int>> components(const GrayImage& labels, std::uint8_t label) {
  std::vector<std::vector<int>> out;
  std::vector<std::uint8_t> seen(labels.pixels.size(), 0);
  const int w = labels.width, h = labels.height;
  for (int start = 0; start < w * h; ++start) {
    if (seen[static_cast<std::size_t>(start)] ||
        labels.pixels[static_cast<std::size_t>(start)] != label)
      continue;
    std::vector<int> comp{start};
    seen[static_cast<std::size_t>(start)] = 1;
    for (std::size_t k = 0; k < comp.size(); ++k) {
      const int p = comp[k], c = p % w, r = p / w;
      const int nb[4][2] = {{c - 1, r}, {c + 1, r}, {c, r - 1}, {c, r + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= h) continue;
        const int i = q[1] * w + q[0];
        if (seen[static_cast<std::size_t>(i)] ||
            labels.pixels[static_cast<std::size_t>(i)] != label)
          continue;
        seen[static_cast<std::size_t>(i)] = 1;
        comp.push_back(i);
      }
    }
    out.push_back(std::move(comp));
  }
  return out;
}

// The "centre" of a mask component: its centroid, or the component pixel nearest to it when
// the centroid falls outside (crescents).
Vec2 centreOf(const std::vector<int>& comp, int w) {
  double sx = 0.0, sy = 0.0;
  for (const int p : comp) {
    sx += p % w;
    sy += p / w;
  }
  const Vec2 c{sx / static_cast<double>(comp.size()), sy / static_cast<double>(comp.size())};
  Vec2 best = c;
  double bestD = 1e300;
  for (const int p : comp) {
    const double dx = p % w - c.x, dy = p / w - c.y, d = dx * dx + dy * dy;
    if (d < bestD) {
      bestD = d;
      best = {static_cast<double>(p % w), static_cast<double>(p / w)};
    }
  }
  return best;
}

void timeSynthetic(int frames) {
  SpeckleFrameSpec spec;  // 640 x 480, dark ellipse in a brighter background
  const GrayImage img = renderSpeckleFrame(
      spec, [](double c, double r) { return inEllipse(c, r, 330, 250, 120, 80); });
  const Mat4 pose = Mat4::scale(0.2, 0.2, 1.0);
  const auto run = [&](SegmentOptions o, bool isReset, const char* what) {
    auto seg = Segmenter::create(o);
    SliceContours out;
    std::vector<double> ms;
    for (int i = 0; i < frames + 10; ++i) {
      if (isReset) seg->reset();
      const auto t0 = Clock::now();
      auto r = seg->segment(img.view(), pose, out);
      const auto t1 = Clock::now();
      if (!r) {
        std::printf("  %s: error %s\n", what, r.error().message.c_str());
        return;
      }
      if (i >= 10) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    const Timing t = summarize(ms);
    std::printf("  %-48s median %.3f ms  mean %.3f  max %.3f  (%zu contour(s))\n", what, t.medianMs,
                t.meanMs, t.maxMs, out.contours.size());
  };
  std::printf(
      "time per 640x480 frame (0.2 mm pixels, a 48 x 32 mm dark ellipse), %d frames, 1 OpenCV "
      "thread:\n",
      frames);
  SegmentOptions region;
  SegmentOptions radial;
  radial.boundary = SegmentOptions::Boundary::Radial;
  run(region, false, "Region, tracking (prior: the last frame)");
  run(region, true, "Region, seeded (reset before every frame)");
  run(radial, false, "Radial, tracking");
  run(radial, true, "Radial, seeded");
  SegmentOptions full = region;
  full.downsample = 1;
  run(full, false, "Region, tracking, downsample 1 (full resolution)");
  SegmentOptions th;
  th.mode = SegmentOptions::Mode::Threshold;
  th.windowBits = 8;
  th.windowLo = 0;
  th.windowHi = 90;
  run(th, false, "Threshold 0..90 (full resolution)");
}

const char* nameOf(SegmentOptions::Boundary b) {
  return b == SegmentOptions::Boundary::Region ? "Region" : "Radial";
}

void syntheticDice() {
  std::printf(
      "synthetic 640x480 frames, 0.2 mm pixels, seed at the image centre, 4 noise draws each "
      "(Dice vs the analytic region, mean / worst):\n");
  const Mat4 pose = Mat4::scale(0.2, 0.2, 1.0);
  struct Case {
    const char* name;
    double target, background, grain;
  };
  const auto inside = [](double c, double r) { return inEllipse(c, r, 330, 250, 120, 80); };
  const GrayImage truth = maskWhere(640, 480, inside);
  for (const Case& k : {Case{"dark ellipse (cyst), grain 1.5 px", 50, 140, 1.5},
                        Case{"bright ellipse, grain 1.5 px", 170, 70, 1.5},
                        Case{"dark ellipse, grain 3 px (coarse)", 50, 140, 3.0},
                        Case{"low contrast 90 vs 140", 90, 140, 1.5},
                        Case{"bright ellipse, grain 3 px", 170, 70, 3.0},
                        Case{"low contrast 100 vs 140, grain 2 px", 100, 140, 2.0}}) {
    std::printf("  %-38s", k.name);
    for (const auto boundary :
         {SegmentOptions::Boundary::Region, SegmentOptions::Boundary::Radial}) {
      double sum = 0.0, worst = 1.0;
      for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        SpeckleFrameSpec spec;
        spec.targetGray = k.target;
        spec.backgroundGray = k.background;
        spec.grainPx = k.grain;
        spec.seed = seed;
        const GrayImage img = renderSpeckleFrame(spec, inside);
        SegmentOptions o;
        o.boundary = boundary;
        auto seg = Segmenter::create(o);
        auto r = seg->segment(img.view(), pose);
        const double dice = r ? contourDice(*r, pose, truth) : 0.0;
        sum += dice;
        worst = std::min(worst, dice);
      }
      std::printf("  %s %.3f / %.3f", nameOf(boundary), sum / 4.0, worst);
    }
    std::printf("\n");
  }
}

// A 40-frame sweep: the ellipse drifts 1.5 px a frame and breathes +-25 %, fresh speckle each
// frame; each frame's prior is the last result. Then 20 frames of a target touching a
// neighbour of the same gray level behind a 6 px septum of background gray. Dice per frame:
// mean and worst.
void syntheticSweeps() {
  const Mat4 pose = Mat4::scale(0.2, 0.2, 1.0);
  std::printf("synthetic sweeps (a new speckle draw each frame), Dice mean / worst:\n");
  for (const auto boundary : {SegmentOptions::Boundary::Region, SegmentOptions::Boundary::Radial}) {
    SegmentOptions o;
    o.boundary = boundary;
    auto seg = Segmenter::create(o);
    double sum = 0.0, worst = 1.0;
    for (int f = 0; f < 40; ++f) {
      const double cx = 260 + 1.5 * f, s = 1.0 + 0.25 * std::sin(f / 6.0);
      const auto inside = [&](double c, double r) {
        return inEllipse(c, r, cx, 240, 100 * s, 70 * s);
      };
      SpeckleFrameSpec spec;
      spec.targetGray = 60;
      spec.backgroundGray = 140;
      spec.seed = 1000 + static_cast<std::uint32_t>(f);
      auto r = seg->segment(renderSpeckleFrame(spec, inside).view(), pose);
      const double dice = r ? contourDice(*r, pose, maskWhere(640, 480, inside)) : 0.0;
      sum += dice;
      worst = std::min(worst, dice);
    }
    std::printf("  drifting, breathing ellipse, 40 frames, %s: %.3f / %.3f\n", nameOf(boundary),
                sum / 40.0, worst);
    auto seg2 = Segmenter::create(o);
    sum = 0.0;
    worst = 1.0;
    const auto target = [](double c, double r) { return inEllipse(c, r, 300, 240, 80, 60); };
    const auto neighbour = [](double c, double r) { return inEllipse(c, r, 454, 240, 70, 70); };
    const GrayImage truth = maskWhere(640, 480, target);
    for (int f = 0; f < 20; ++f) {
      SpeckleFrameSpec spec;
      spec.targetGray = 50;
      spec.backgroundGray = 140;
      spec.seed = 50 + static_cast<std::uint32_t>(f);
      // Both regions dark; the 4 px gap between them (a septum) and the rest background.
      const GrayImage img = renderSpeckleFrame(
          spec, [&](double c, double r) { return target(c, r) || neighbour(c, r); });
      auto r = seg2->segment(img.view(), pose);
      const double dice = r ? contourDice(*r, pose, truth) : 0.0;
      sum += dice;
      worst = std::min(worst, dice);
    }
    std::printf(
        "  touching a same-gray neighbour behind a 4 px septum, 20 frames, %s: %.3f / %.3f\n",
        nameOf(boundary), sum / 20.0, worst);
  }
}

std::map<std::string, double> readPixelSizes(const fs::path& csv) {
  std::map<std::string, double> out;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string name, px;
    if (std::getline(ss, name, ',') && std::getline(ss, px, ',')) out[name] = std::atof(px.c_str());
  }
  return out;
}

void hc18(const fs::path& dir, const SegmentOptions& base, const char* label) {
  const auto sizes = readPixelSizes(dir / "training_set_pixel_size_and_HC.csv");
  std::printf("HC18 fetal heads (seed: centre of the annotation), %s:\n", label);
  double sum = 0.0;
  int n = 0;
  for (const char* id : {"000", "001", "002", "003", "010"}) {
    auto img = readGrayImage(dir / (std::string(id) + "_HC.png"));
    auto ann = readGrayImage(dir / (std::string(id) + "_HC_Annotation.png"));
    const auto px = sizes.find(std::string(id) + "_HC.png");
    if (!img || !ann || px == sizes.end()) {
      std::printf("  %s: missing (%s)\n", id,
                  img ? "annotation or pixel size" : img.error().message.c_str());
      continue;
    }
    for (auto& p : ann->pixels) p = p > 127 ? 255 : 0;
    const auto comps = components(*ann, 255);
    if (comps.empty()) continue;
    const auto& biggest = *std::max_element(comps.begin(), comps.end(),
                                            [](auto& a, auto& b) { return a.size() < b.size(); });
    const Vec2 c = centreOf(biggest, ann->width);
    const Mat4 pose = Mat4::scale(px->second, px->second, 1.0);
    SegmentOptions o = base;
    o.seedMm = Vec2{c.x * px->second, c.y * px->second};
    auto seg = Segmenter::create(o);
    const auto t0 = Clock::now();
    auto r = seg->segment(img->view(), pose);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double dice = r ? contourDice(*r, pose, *ann) : 0.0;
    sum += dice;
    ++n;
    std::printf("  %s_HC (%.3f mm/px): Dice %.3f, %zu contour(s), %.2f ms\n", id, px->second, dice,
                r ? r->contours.size() : 0, ms);
  }
  if (n > 0) std::printf("  mean Dice %.3f\n", sum / n);
}

void usgra(const fs::path& dir, const SegmentOptions& base, const char* label) {
  // No pixel size ships with usgra-seg; 0.1 mm/px is assumed (it only scales the mm options).
  const double pxMm = 0.1;
  const Mat4 pose = Mat4::scale(pxMm, pxMm, 1.0);
  std::printf(
      "usgra-seg nerve/vessel masks (seed: centre of each mask part > 200 px; %.1f mm/px assumed), "
      "%s:\n",
      pxMm, label);
  double sum = 0.0;
  int n = 0;
  for (const char* id : {"0000", "0001", "0002"}) {
    auto img = readGrayImage(dir / (std::string(id) + ".png"));
    auto mask = readGrayImage(dir / (std::string(id) + "_mask.png"));
    if (!img || !mask) {
      std::printf("  %s: missing\n", id);
      continue;
    }
    // The masks are indexed PNGs (0 black, 1 dark red, 2 dark green) read as the palette's
    // luminance: 0, 38, 75.
    for (auto& p : mask->pixels) p = p == 0 ? 0 : (p < 57 ? 1 : 2);
    for (std::uint8_t label8 : {std::uint8_t{1}, std::uint8_t{2}}) {
      for (const auto& comp : components(*mask, label8)) {
        if (comp.size() < 200) continue;
        GrayImage truth;
        truth.width = mask->width;
        truth.height = mask->height;
        truth.pixels.assign(mask->pixels.size(), 0);
        for (const int p : comp) truth.pixels[static_cast<std::size_t>(p)] = 255;
        const Vec2 c = centreOf(comp, mask->width);
        SegmentOptions o = base;
        o.seedMm = Vec2{c.x * pxMm, c.y * pxMm};
        auto seg = Segmenter::create(o);
        auto r = seg->segment(img->view(), pose);
        const double dice = r ? contourDice(*r, pose, truth) : 0.0;
        sum += dice;
        ++n;
        std::printf("  %s label %d part at (%.0f, %.0f), %zu px: Dice %.3f, %zu contour(s)\n", id,
                    label8, c.x, c.y, comp.size(), dice, r ? r->contours.size() : 0);
      }
    }
  }
  if (n > 0) std::printf("  mean Dice %.3f over %d parts\n", sum / n, n);
}

}  // namespace

int main(int argc, char** argv) {
  fs::path data = fs::path(CONTESSA_SOURCE_DIR).parent_path() / "shared" / "data";
  int frames = 300;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::max(1, std::atoi(argv[++i]));
    } else {
      data = a;
    }
  }
  setSegmentationThreads(1);
  timeSynthetic(frames);
  syntheticDice();
  syntheticSweeps();
  SegmentOptions region;
  SegmentOptions radial;
  radial.boundary = SegmentOptions::Boundary::Radial;
  hc18(data / "hc18-subset", region, "Region (default)");
  hc18(data / "hc18-subset", radial, "Radial");
  usgra(data / "usgra-seg-subset", region, "Region (default)");
  usgra(data / "usgra-seg-subset", radial, "Radial");
  return 0;
}
