// `contessa segment` from the command line: a phantom sweep to contours that reconstruct, the
// real PLUS recordings, and faults that keep the slices before them.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "acquire/replay_source.hpp"
#include "acquire/sequence_writer.hpp"
#include "recon/contour_ops.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/region_overlap.hpp"
#include "support/cli_run.hpp"
#include "support/error_text.hpp"
#include "support/paths.hpp"

using namespace contessa;
using test::runContessa;

namespace {

// `contessa segment SWEEP FLAGS -o OUT`, which must succeed, and the contours it wrote.
recon::ContourStack segmented(const std::filesystem::path& sweep, const std::string& flags,
                              const std::filesystem::path& out) {
  const auto r = runContessa("segment " + sweep.string() + flags + " -o " + out.string());
  INFO(r.err);
  REQUIRE(r.exitCode == 0);
  auto stack = recon::readContourStack(out, nullptr);
  REQUIRE_MESSAGE(stack.has_value(), test::errorText(stack));
  return *std::move(stack);
}

// `after` is `before` with at most its shallow concavities filled (up to 5% of the area) and
// the whole slice moved to the edge level (by at most 1 mm either way): the same parts, each
// within those bounds of its area.
void checkSameOrFilledAndMoved(const recon::SliceContours& before,
                               const recon::SliceContours& after) {
  CHECK(before.zMm == after.zMm);
  REQUIRE(before.contours.size() == after.contours.size());
  for (std::size_t c = 0; c < before.contours.size(); ++c) {
    const std::vector<recon::Vec2>& p = before.contours[c].points;
    const double a = std::abs(recon::signedArea(p));
    double perimeter = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      perimeter += recon::length(p[(i + 1) % p.size()] - p[i]);
    const double b = std::abs(recon::signedArea(after.contours[c].points));
    CHECK(b >= a - perimeter * 1.0);
    CHECK(b <= 1.05 * (a + perimeter * 1.0 + 3.15));  // out by 1 mm: + perimeter + pi
  }
}

}  // namespace

TEST_SUITE("apps") {
  TEST_CASE("a phantom sweep segments into contours that reconstruct into a closed surface") {
    const auto dir = test::scratchDir("cli-segment");
    const auto sweep = dir / "p.igs.mha", contours = dir / "p.json", surface = dir / "p.ply";
    REQUIRE(runContessa("phantom --shape prostate -o " + sweep.string()).exitCode == 0);
    const recon::ContourStack stack = segmented(sweep, "", contours);
    CHECK(stack.slices.size() == 24);
    auto r = runContessa("recon " + contours.string() + " -o " + surface.string());
    INFO(r.err);
    CHECK(r.exitCode == 0);
    CHECK(r.out.find("closed") != std::string::npos);
    // Without the shape prior across frames the same sweep gives other contours.
    const recon::ContourStack freeStack = segmented(sweep, " --trend-band-mm 0", dir / "free.json");
    CHECK(freeStack.slices.size() == 24);
    CHECK_FALSE(freeStack.slices == stack.slices);
    // --median-window 0: the slices as tracked; they differ where the median changed a part.
    const recon::ContourStack unfiltered =
        segmented(sweep, " --median-window 0", dir / "unfiltered.json");
    REQUIRE(unfiltered.slices.size() == 24);
    CHECK_FALSE(unfiltered.slices == stack.slices);
    // No window at the sweep's ends, which the pass does not segment again: at most their
    // shallow concavities are filled (SegmentOptions::concavityFillShare, 5% of the area) and
    // they are moved to the edge level (SegmentOptions::edgeLevelRangeDb).
    checkSameOrFilledAndMoved(unfiltered.slices.front(), stack.slices.front());
    checkSameOrFilledAndMoved(unfiltered.slices.back(), stack.slices.back());
    // --no-refine: the median alone, without the second pass around it (segment_refine.hpp).
    const recon::ContourStack once = segmented(sweep, " --no-refine", dir / "once.json");
    REQUIRE(once.slices.size() == 24);
    CHECK_FALSE(once.slices == stack.slices);
    checkSameOrFilledAndMoved(once.slices.front(),
                              stack.slices.front());  // the ends are not refined
    checkSameOrFilledAndMoved(once.slices.back(), stack.slices.back());
    // --dynamic-range-db 0: the second pass without the edge level; another span moves it.
    const recon::ContourStack unplaced =
        segmented(sweep, " --dynamic-range-db 0", dir / "unplaced.json");
    const recon::ContourStack wider = segmented(sweep, " --dynamic-range-db 70", dir / "wide.json");
    REQUIRE(unplaced.slices.size() == 24);
    REQUIRE(wider.slices.size() == 24);
    CHECK_FALSE(unplaced.slices == stack.slices);
    CHECK_FALSE(wider.slices == stack.slices);
    for (const char* bad :
         {" --dynamic-range-db 5", " --dynamic-range-db -1", " --dynamic-range-db x"}) {
      const auto refused =
          runContessa("segment " + sweep.string() + bad + " -o " + (dir / "bad.json").string());
      CHECK(refused.exitCode == 2);
      CHECK(refused.err.find("--dynamic-range-db") != std::string::npos);
    }
  }

  TEST_CASE("--keep-shadows keeps the acoustic shadow under the gland's last section as a part") {
    // Phantom draw 8: the shadow below the last, smallest section reads as dark as the gland
    // (tests/phantom/segment_phantom_test.cpp); dropped by default, kept with the flag.
    const auto dir = test::scratchDir("cli-segment-shadows");
    const auto sweep = dir / "p8.igs.mha", dropped = dir / "dropped.json", kept = dir / "kept.json";
    REQUIRE(runContessa("phantom --shape prostate --seed 8 -o " + sweep.string()).exitCode == 0);
    const recon::ContourStack a = segmented(sweep, "", dropped);
    const recon::ContourStack b = segmented(sweep, " --keep-shadows", kept);
    REQUIRE(a.slices.size() == b.slices.size());
    std::size_t mostDropped = 0, mostKept = 0;
    for (const auto& s : a.slices) mostDropped = std::max(mostDropped, s.contours.size());
    for (const auto& s : b.slices) mostKept = std::max(mostKept, s.contours.size());
    CHECK(mostDropped == 1);
    CHECK(mostKept >= 2);
  }

  TEST_CASE(
      "the Prostate10 recording segments with a fixed spacing; joined with its tilting tracker it "
      "stops with exit 2 and keeps the slices before") {
    const auto dir = test::scratchDir("cli-segment-p10");
    const std::string video =
        (test::sharedDataDir() / "plus-prostate10/Prostate10_video.igs.mhd").string();
    const std::string tracker =
        (test::sharedDataDir() / "plus-prostate10/Prostate10_tracker.igs.mha").string();
    auto r = runContessa("segment " + video + " --spacing-mm 1 -o " + (dir / "a.json").string());
    INFO(r.err);
    CHECK(r.exitCode == 0);
    CHECK(r.err.find("'Kinds' repeats") != std::string::npos);
    r = runContessa("segment " + video + " --tracker " + tracker + " -o " +
                    (dir / "b.json").string());
    CHECK(r.exitCode == 2);
    CHECK(r.err.find("tilted") != std::string::npos);
    CHECK(r.err.find("were written") != std::string::npos);
    CHECK(std::filesystem::exists(dir / "b.json"));
  }

  TEST_CASE(
      "a cut recording stops with exit 2 naming the frame, after writing the slices before it") {
    const auto dir = test::scratchDir("cli-segment-cut");
    const auto sweep = dir / "p.igs.mha";
    REQUIRE(runContessa("phantom --shape prostate -o " + sweep.string()).exitCode == 0);
    const auto size = std::filesystem::file_size(sweep);
    std::filesystem::resize_file(sweep, size - 352 * 288 * 5 - 100);
    auto r = runContessa("segment " + sweep.string() + " -o " + (dir / "p.json").string());
    CHECK(r.exitCode == 2);
    CHECK(r.err.find("frame 18 of 24 is cut off") != std::string::npos);
    auto stack = recon::readContourStack(dir / "p.json", nullptr);
    REQUIRE(stack.has_value());
    CHECK(stack->slices.size() == 18);
  }

  TEST_CASE(
      "a sweep whose first frame is too small to seed on gets that frame back once the next ones "
      "are tracked") {
    // The branching tube's first section (2.4 mm across, this speckle draw) yields nothing when
    // seeded; the next frame seeds, two more are tracked, and the first is segmented again
    // backwards with them as its prior (measured: Dice 0.86 against its true section).
    const auto dir = test::scratchDir("cli-segment-back");
    const auto sweep = dir / "t.igs.mha", truthPath = dir / "t-truth.json",
               contours = dir / "t.json";
    REQUIRE(runContessa("phantom --shape tube-split --seed 5 -o " + sweep.string() + " --truth " +
                        truthPath.string())
                .exitCode == 0);
    const auto r = runContessa("segment " + sweep.string() + " -o " + contours.string());
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    auto stack = recon::readContourStack(contours, nullptr);
    auto truth = recon::readContourStack(truthPath, nullptr);
    REQUIRE_MESSAGE(stack.has_value(), test::errorText(stack));
    REQUIRE_MESSAGE(truth.has_value(), test::errorText(truth));
    REQUIRE(stack->slices.size() == 24);
    CHECK(r.out.find("(0 empty") != std::string::npos);
    const recon::SliceContours& first = stack->slices.front();
    const recon::SliceContours& trueFirst = truth->slices.front();
    CHECK(first.zMm == doctest::Approx(trueFirst.zMm));
    CHECK(recon::regionOverlap(first, trueFirst, 0.1).dice >= 0.6);
  }

  TEST_CASE(
      "frames where the target is lost mid-sweep are named in a warning, and recon warns of the "
      "gap they leave; a recording without a target says so") {
    // The phantom's gland sweep with frames 9 and 11 blanked (flat gray, as a probe lifted off
    // the skin) and frame 10 marked INVALID (skipped): nothing is found there, the gland (lost
    // at full size, not ended) is found again on frame 12 with its last contours as the prior,
    // and the slices written skip z over the three frames.
    const auto dir = test::scratchDir("cli-segment-lost");
    const auto sweep = dir / "p.igs.mha", blanked = dir / "b.igs.mha", contours = dir / "b.json",
               cutOff = dir / "c.igs.mha";
    const auto truthPath = dir / "truth.json";
    REQUIRE(runContessa("phantom --shape prostate -o " + sweep.string() + " --truth " +
                        truthPath.string())
                .exitCode == 0);
    {
      auto source = acquire::ReplaySource::open(sweep.string());
      REQUIRE(source.has_value());
      auto writer = acquire::SequenceWriter::open(blanked.string(), 352, 288, {});
      REQUIRE(writer.has_value());
      acquire::Frame f;
      auto cut = acquire::SequenceWriter::open(cutOff.string(), 352, 288, {});
      REQUIRE(cut.has_value());
      while (source->next(f).value_or(false)) {
        acquire::Frame g = f;
        if (f.index == 9 || f.index == 11) std::fill(f.pixels.begin(), f.pixels.end(), 100);
        if (f.index == 10) f.isValid = false;
        REQUIRE(writer->append(f).has_value());
        if (g.index >= 20) std::fill(g.pixels.begin(), g.pixels.end(), 100);
        REQUIRE(cut->append(g).has_value());
      }
      REQUIRE(writer->close().has_value());
      REQUIRE(cut->close().has_value());
    }
    auto r = runContessa("segment " + blanked.string() + " -o " + contours.string());
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    CHECK(r.err.find("no contours on 2 frames segmented between frames with them (frames 9-11)") !=
          std::string::npos);
    CHECK(r.err.find("frame 10 is marked INVALID") != std::string::npos);
    CHECK(r.out.find("21 slices with contours (2 empty, 1 skipped") != std::string::npos);
    CHECK(r.err.find("vanished") == std::string::npos);  // found again
    // --lost-share 0: the gland vanishing has ended it, and nothing comes after the gap.
    const auto ended = runContessa("segment " + blanked.string() + " --lost-share 0 -o " +
                                   (dir / "ended.json").string());
    CHECK(ended.exitCode == 0);
    CHECK(ended.out.find("9 slices with contours (14 empty, 1 skipped") != std::string::npos);
    {
      // Found again on the next frame and tracked to the sweep's end as well as without the
      // gap (measured: the worst slice after it at Dice 0.95).
      auto stack = recon::readContourStack(contours, nullptr);
      auto truth = recon::readContourStack(truthPath, nullptr);
      REQUIRE(stack.has_value());
      REQUIRE(truth.has_value());
      REQUIRE(stack->slices.size() == 21);
      double worst = 1.0;
      for (std::size_t k = 9; k < 21; ++k) {
        CHECK(stack->slices[k].zMm == doctest::Approx(truth->slices[k + 3].zMm));
        worst =
            std::min(worst, recon::regionOverlap(stack->slices[k], truth->slices[k + 3], 0.2).dice);
      }
      CHECK(worst > 0.92);
    }
    r = runContessa("recon " + contours.string() + " -o " + (dir / "b.ply").string());
    INFO(r.err);
    CHECK(r.exitCode == 0);
    CHECK(r.err.find("slices 8 and 9 (z") != std::string::npos);
    CHECK(r.err.find("4.0 times the stack's spacing of 1.50 mm") != std::string::npos);
    // Frames 20-23 blanked: the gland is lost at full size after frame 19 and not found again.
    r = runContessa("segment " + cutOff.string() + " -o " + (dir / "c.json").string());
    CHECK(r.exitCode == 0);
    CHECK(r.err.find("the target vanished while its section was still large, after frame 19, "
                     "and was not found again by the sweep's end (4 frames after it") !=
          std::string::npos);
    CHECK(r.err.find("between frames with them") == std::string::npos);
    // The sweep as recorded: no such warning from either.
    r = runContessa("segment " + sweep.string() + " -o " + (dir / "p.json").string());
    CHECK(r.exitCode == 0);
    CHECK(r.err.find("between frames with them") == std::string::npos);
    CHECK(r.err.find("vanished") == std::string::npos);
    r = runContessa("recon " + (dir / "p.json").string() + " -o " + (dir / "p.ply").string());
    CHECK(r.exitCode == 0);
    CHECK(r.err.find("apart") == std::string::npos);
    // PLUS's stepper recording of a wire phantom holds no dark target at the image centre.
    r = runContessa("segment " +
                    (test::sharedDataDir() /
                     "plus-vlcus-stepper/SegmentationTest_VLCUS_RandomStepperMotionData2.igs.mha")
                        .string() +
                    " -o " + (dir / "vlcus.json").string());
    CHECK(r.exitCode == 0);
    CHECK(r.err.find("no target at the image centre (--seed X,Y) on any of the 201 frames "
                     "segmented: the contours written are empty") != std::string::npos);
  }

  TEST_CASE("bad segment options are refused with exit 2") {
    CHECK(runContessa("segment").exitCode == 2);
    const std::string video =
        (test::sharedDataDir() / "plus-prostate10/Prostate10_video.igs.mhd").string();
    CHECK(runContessa("segment " + video + " -o /tmp/x.json --mode fancy").exitCode == 2);
    CHECK(runContessa("segment " + video + " -o /tmp/x.json --seed 1").exitCode == 2);
    CHECK(runContessa("segment /nonexistent.mha -o /tmp/x.json").exitCode == 2);
    const auto band = runContessa("segment " + video + " -o /tmp/x.json --trend-band-mm -1");
    CHECK(band.exitCode == 2);
    CHECK(band.err.find("--trend-band-mm") != std::string::npos);
    for (const char* bad : {"-1", "1.5", "two"}) {
      const auto w = runContessa("segment " + video + " -o /tmp/x.json --median-window " + bad);
      CHECK(w.exitCode == 2);
      CHECK(w.err.find("--median-window") != std::string::npos);
      const auto l = runContessa("segment " + video + " -o /tmp/x.json --lost-share " + bad);
      CHECK(l.exitCode == 2);
      CHECK(l.err.find("--lost-share") != std::string::npos);
    }
  }
}
