// `contessa segment`: a recorded sweep -> contours in mm, one slice per frame.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "acquire/replay_source.hpp"
#include "acquire/sweep_alignment.hpp"
#include "apps/cli_args.hpp"
#include "apps/commands.hpp"
#include "platform/log.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/segment.hpp"
#include "recon/segment_refine.hpp"
#include "recon/segment_sweep.hpp"
#include "recon/slice_median.hpp"
#include "recon/stack_gaps.hpp"

namespace contessa::app {
namespace {

int report(const Error& e) {
  std::fprintf(stderr, "contessa segment: %s\n", e.message.c_str());
  return exitCodeFor(e);
}

// Frames without contours between frames with them (the target lost mid-sweep: a surface then
// bridges them), or none with contours at all: a warning naming the frames, so that neither
// passes for a good result. `frameIndex[k]` is perFrame[k]'s frame in the recording.
void warnAboutGaps(const std::string& input, const std::vector<recon::SliceContours>& perFrame,
                   const std::vector<std::uint64_t>& frameIndex, const recon::SegmentOptions& so) {
  if (perFrame.empty()) return;
  const bool anyFound =
      std::any_of(perFrame.begin(), perFrame.end(),
                  [](const recon::SliceContours& s) { return !s.contours.empty(); });
  if (!anyFound) {
    const std::string where =
        so.mode == recon::SegmentOptions::Mode::Threshold
            ? "no pixel within the window"
            : (so.seedMm ? "no target at the seed" : "no target at the image centre (--seed X,Y)");
    log::warn(input + ": " + where + " on any of the " + std::to_string(perFrame.size()) +
              " frames segmented: the contours written are empty");
    return;
  }
  const std::vector<recon::IndexRun> runs = recon::emptyRunsWithin(perFrame);
  if (runs.empty()) return;
  std::string list;
  std::size_t count = 0;
  for (const recon::IndexRun& r : runs) {
    if (!list.empty()) list += ", ";
    list += std::to_string(frameIndex[r.first]);
    if (r.last != r.first) {
      list += '-';
      list += std::to_string(frameIndex[r.last]);
    }
    count += r.last - r.first + 1;
  }
  log::warn(input + ": no contours on " + std::to_string(count) + " frame" +
            (count == 1 ? "" : "s") + " segmented between frames with them (frame" +
            (list.find_first_of(",-") == std::string::npos ? " " : "s ") + list +
            "): where the target runs through them it was lost there, and a surface made from "
            "these contours bridges them");
}

Expected<std::pair<double, double>> parsePair(const std::string& text, const std::string& name) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos)
    return fail(ErrorCode::BadInput, name + ": expected two numbers A,B, got '" + text + "'");
  auto a = parseNumber(text.substr(0, comma), name, -1e6, 1e6);
  if (!a) return std::unexpected(a.error());
  auto b = parseNumber(text.substr(comma + 1), name, -1e6, 1e6);
  if (!b) return std::unexpected(b.error());
  return std::pair{*a, *b};
}

// Frames tilted more than this from the first frame's plane are not parallel slices.
constexpr double kMaxTiltDeg = 1.0;

}  // namespace

int runSegment(const std::vector<std::string>& argv) {
  auto parsed =
      parseArgs(argv,
                {"-o", "--out", "--seed", "--mode", "--boundary", "--window", "--transform",
                 "--tracker", "--spacing-mm", "--min-area-mm2", "--trend-band-mm",
                 "--median-window", "--dynamic-range-db", "--lost-share"},
                {"--quiet", "--keep-shadows", "--no-refine"});
  if (!parsed) return report(parsed.error());
  const Args& args = *parsed;
  if (args.positional.size() != 1)
    return report(Error{ErrorCode::BadInput, "expected one SEQUENCE (.mha/.mhd)"});
  const std::string input = args.positional[0];
  auto out = args.get("-o");
  if (!out) out = args.get("--out");
  if (!out) return report(Error{ErrorCode::BadInput, "missing -o CONTOURS.json"});
  recon::SegmentOptions so;
  so.maxTiltDeg = kMaxTiltDeg;  // frames within it are taken as parallel (their centre's z)
  if (auto b = args.get("--boundary")) {
    if (*b == "region") {
      so.boundary = recon::SegmentOptions::Boundary::Region;
    } else if (*b == "radial") {
      so.boundary = recon::SegmentOptions::Boundary::Radial;
    } else {
      return report(Error{ErrorCode::BadInput, "--boundary: region or radial, got '" + *b + "'"});
    }
  }
  if (auto m = args.get("--mode")) {
    if (*m == "ultrasound") {
      so.mode = recon::SegmentOptions::Mode::Ultrasound;
    } else if (*m == "threshold") {
      so.mode = recon::SegmentOptions::Mode::Threshold;
      so.windowBits = 8;
      so.windowLo = 128;
      so.windowHi = 255;
    } else {
      return report(
          Error{ErrorCode::BadInput, "--mode: ultrasound or threshold, got '" + *m + "'"});
    }
  }
  if (auto s = args.get("--seed")) {
    auto p = parsePair(*s, "--seed");
    if (!p) return report(p.error());
    so.seedMm = recon::Vec2{p->first, p->second};
  }
  if (auto w = args.get("--window")) {
    auto p = parsePair(*w, "--window");
    if (!p) return report(p.error());
    // Gray levels of the 8-bit frames, or values of a wider scale (a 12-bit CT window).
    so.windowBits = p->second > 255 ? 12 : 8;
    if (p->second > 4095) so.windowBits = 16;
    so.windowLo = static_cast<int>(std::lround(p->first));
    so.windowHi = static_cast<int>(std::lround(p->second));
  }
  if (auto a = args.get("--min-area-mm2")) {
    auto v = parseNumber(*a, "--min-area-mm2", 0.0, 1e6);
    if (!v) return report(v.error());
    so.minAreaMm2 = *v;
  }
  if (auto a = args.get("--trend-band-mm")) {
    auto v = parseNumber(*a, "--trend-band-mm", 0.0, 100.0);
    if (!v) return report(v.error());
    so.trendBandMm = *v;  // 0: no shape prior across frames
  }
  if (args.has("--keep-shadows")) so.dropShadows = false;  // targets stacked along the beam
  if (auto l = args.get("--lost-share")) {
    auto v = parseNumber(*l, "--lost-share", 0.0, 1.0);
    if (!v) return report(v.error());
    so.lostAreaShare = *v;  // 0: a tracked target that vanishes has ended, whatever its size
  }
  if (auto d = args.get("--dynamic-range-db")) {
    auto v = parseNumber(*d, "--dynamic-range-db", 0.0, 200.0);
    if (!v) return report(v.error());
    if (*v != 0.0 && *v < 10.0)
      return report(Error{ErrorCode::BadInput,
                          "--dynamic-range-db: 0 (no edge level) or 10..200 dB, got '" + *d + "'"});
    so.edgeLevelRangeDb = *v;  // the second pass's edge level (0: off)
  }
  recon::SliceMedianOptions mo;
  mo.minAreaMm2 = so.minAreaMm2;
  if (auto w = args.get("--median-window")) {
    auto v = parseNumber(*w, "--median-window", 0.0, 50.0);
    if (!v) return report(v.error());
    if (*v != std::floor(*v))
      return report(Error{ErrorCode::BadInput,
                          "--median-window: a whole number of slices, got '" + *w + "'"});
    mo.halfWindow = static_cast<std::size_t>(*v);  // 0: no median across slices
  }
  // The threshold mode's windows (CT, MR) have no speckle spurs to take out.
  if (so.mode == recon::SegmentOptions::Mode::Threshold && !args.get("--median-window"))
    mo.halfWindow = 0;
  acquire::ReplayOptions ro;
  if (auto t = args.get("--transform")) ro.transformName = *t;
  if (auto t = args.get("--tracker")) ro.trackerPath = *t;
  if (auto s = args.get("--spacing-mm")) {
    auto v = parseNumber(*s, "--spacing-mm", 1e-3, 1e3);
    if (!v) return report(v.error());
    ro.sliceSpacingMm = *v;
  }
  auto segmenter = recon::Segmenter::create(so);
  if (!segmenter) return report(segmenter.error());
  recon::SweepSegmenter sweep(std::move(*segmenter));
  auto source = acquire::ReplaySource::open(input, ro);
  if (!source) return report(source.error());

  // Segment frame by frame; on a fault, keep the slices before it and still write them.
  // perFrame: one slice per frame segmented (possibly without contours), in frame order;
  // kept: those frames' pixels for the second pass (refineSweep), let go where no longer
  // needed: before the target is found only the kLookBackFrames the revision may recover, and
  // after it none that gave nothing (no later step gives them contours) — memory for the
  // frames the target spans, plus two.
  // (--median-window 0 turns it off too: the pass refines around the filtered slices.)
  const bool refine = so.mode == recon::SegmentOptions::Mode::Ultrasound && mo.halfWindow > 0 &&
                      !args.has("--no-refine");
  std::vector<recon::SliceContours> perFrame;
  std::vector<std::uint64_t> frameIndex;  // frameIndex[k]: perFrame[k]'s frame in the recording
  // isLost: the target lost at full size after frame lostAfter and not found since
  // (Segmenter::Phase::Lost, then Ended once looked for long enough).
  bool isLost = false;
  std::uint64_t lostAfter = 0, lastFound = 0;
  std::vector<recon::KeptFrame> kept;
  std::optional<Error> fault;
  std::optional<Mat4> align;
  std::size_t frames = 0, skipped = 0, empty = 0, replaced = 0;
  bool found = false;
  acquire::Frame frame;
  recon::SliceContours slice;
  recon::SweepRevision revision;
  // The revised first slices (and the frames recovered before them) in place of those returned
  // (they fit: every frame segmented has its entry).
  const auto putRevision = [&] { (void)recon::placeRevision(revision, perFrame); };
  for (;;) {
    auto got = source->next(frame);
    if (!got) {
      fault = got.error();
      break;
    }
    if (!*got) break;
    ++frames;
    if (!frame.isValid || !frame.hasPose) {
      ++skipped;
      log::warn(input + ": frame " + std::to_string(frame.index) +
                (frame.isValid ? " has no pose" : " is marked INVALID") + ": skipped");
      continue;
    }
    if (!align) align = acquire::sweepAlignment(frame.pose);
    const Mat4 pose = *align * frame.pose;
    if (const double tilt = acquire::tiltFromAxialDeg(pose); tilt > kMaxTiltDeg) {
      fault = Error{ErrorCode::BadInput, input + ": frame " + std::to_string(frame.index) +
                                             " is tilted " + std::to_string(tilt) +
                                             " degrees from the first frame's plane: contessa " +
                                             "reconstructs parallel slices only (a stepper sweep)"};
      break;
    }
    // The sweep's first slices, and the frames just before the target was first found, come
    // back revised once five more are tracked.
    if (auto r = sweep.next(frame.view(), pose, slice, revision); !r) {
      fault = r.error().withContext(input + ": frame " + std::to_string(frame.index));
      break;
    }
    putRevision();
    perFrame.push_back(slice);
    frameIndex.push_back(frame.index);
    if (!slice.contours.empty()) {
      lastFound = frame.index;
      isLost = false;
    } else if (!isLost && sweep.segmenter().phase() == recon::Segmenter::Phase::Lost) {
      isLost = true;
      lostAfter = lastFound;
    }
    if (!refine) continue;
    kept.emplace_back();  // kept[k] is perFrame[k]'s frame
    if (!slice.contours.empty()) {
      found = true;
      recon::keepFrame(frame.view(), pose, kept.back());
    } else if (!found) {
      recon::keepFrame(frame.view(), pose, kept.back());
      constexpr std::size_t kBefore = recon::SweepSegmenter::kLookBackFrames;
      if (kept.size() > kBefore) kept[kept.size() - kBefore - 1] = recon::KeptFrame{};
    }
  }
  sweep.finish(revision);  // a sweep too short for the walk walks over what it found
  putRevision();
  for (const std::string& w : source->warnings()) log::warn(w);
  // The second pass: each slice segmented again around its median across slices (which it
  // includes); without it, the median alone, below, after the slices are sorted. A stepper
  // that paused gives frames at one z: the later one wins, before the pass (so the median's
  // window holds each place once) as after it.
  std::optional<Error> refineFault;
  if (refine) {
    std::size_t to = 0;
    for (std::size_t k = 0; k < perFrame.size(); ++k) {
      const bool isRepeated = k + 1 < perFrame.size() && !perFrame[k].contours.empty() &&
                              !perFrame[k + 1].contours.empty() &&
                              std::abs(perFrame[k + 1].zMm - perFrame[k].zMm) < 1e-6;
      if (isRepeated) {
        ++replaced;
        continue;
      }
      if (to != k) {
        perFrame[to] = std::move(perFrame[k]);
        frameIndex[to] = frameIndex[k];
        kept[to] = std::move(kept[k]);
      }
      ++to;
    }
    perFrame.resize(to);
    frameIndex.resize(to);
    kept.resize(to);
    if (auto r = recon::refineSweep(sweep.segmenter(), kept, perFrame, mo); !r)
      refineFault = r.error().withContext(input);
  }
  kept.clear();
  warnAboutGaps(input, perFrame, frameIndex, so);
  if (isLost) {
    const auto framesSinceLost = static_cast<std::size_t>(std::count_if(
        frameIndex.begin(), frameIndex.end(), [&](std::uint64_t i) { return i > lostAfter; }));
    log::warn(input + ": the target vanished while its section was still large, after frame " +
              std::to_string(lostAfter) + ", and was not found again by the sweep's end (" +
              std::to_string(framesSinceLost) + (framesSinceLost == 1 ? " frame" : " frames") +
              " after it; it is looked for on up to eight): where it goes on, it was lost "
              "there, and its contours end there");
  }
  recon::ContourStack stack;
  for (recon::SliceContours& s : perFrame) {
    if (s.contours.empty()) {
      ++empty;
    } else {
      stack.slices.push_back(std::move(s));
    }
  }
  // A sweep running towards -z: turn it half round about x so z grows (nesting does not care
  // that contours then run the other way round).
  if (stack.slices.size() >= 2 &&
      stack.slices.back().zMm < stack.slices.front().zMm) {  // still in frame order
    for (recon::SliceContours& s : stack.slices) {
      s.zMm = -s.zMm;
      for (recon::Polygon& c : s.contours) {
        for (recon::Vec2& p : c.points) p.y = -p.y;
      }
    }
  }
  std::stable_sort(
      stack.slices.begin(), stack.slices.end(),
      [](const recon::SliceContours& a, const recon::SliceContours& b) { return a.zMm < b.zMm; });
  // Frames at the same z (a stepper that paused): the later frame wins.
  std::vector<recon::SliceContours> unique;
  for (recon::SliceContours& s : stack.slices) {
    if (!unique.empty() && std::abs(unique.back().zMm - s.zMm) < 1e-6) {
      unique.back() = std::move(s);
      ++replaced;
    } else {
      unique.push_back(std::move(s));
    }
  }
  stack.slices = std::move(unique);
  // Spurs and notches lasting a frame or two come out (the tracking above never saw this).
  if (!refine) recon::medianAcrossSlices(stack.slices, mo);
  if (auto w = recon::writeContourStack(stack, *out); !w) return report(w.error());
  if (!args.has("--quiet")) {
    std::printf(
        "%s: %zu frames -> %zu slices with contours (%zu empty, %zu skipped, %zu at a repeated z) "
        "-> %s\n",
        input.c_str(), frames, stack.slices.size(), empty, skipped, replaced, out->c_str());
  }
  // A fault in the second pass leaves every slice as the median made it, all written.
  if (refineFault && fault) log::warn(refineFault->message);
  if (fault) {
    std::fprintf(stderr, "contessa segment: %s (the %zu slices before it were written)\n",
                 fault->message.c_str(), stack.slices.size());
    return exitCodeFor(*fault);
  }
  if (refineFault) {
    std::fprintf(stderr,
                 "contessa segment: %s (all %zu slices were written, as the median across slices "
                 "left them)\n",
                 refineFault->message.c_str(), stack.slices.size());
    return exitCodeFor(*refineFault);
  }
  return 0;
}

}  // namespace contessa::app
