// `contessa phantom` and `contessa recover` from the command line.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "acquire/sequence_reader.hpp"
#include "recon/contour_stack_io.hpp"
#include "support/cli_run.hpp"
#include "support/error_text.hpp"
#include "support/paths.hpp"

using namespace contessa;
using test::runContessa;

TEST_SUITE("apps") {
  TEST_CASE(
      "contessa phantom writes a sweep our reader replays and truth with one slice per frame") {
    const auto dir = test::scratchDir("cli-phantom");
    const auto sweep = dir / "torus.igs.mha", truth = dir / "torus_truth.json";
    const auto r =
        runContessa("phantom --shape torus --frames 12 --size 200x160 --seed 7 --compress -o " +
                    sweep.string() + " --truth " + truth.string());
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    auto reader = acquire::SequenceReader::open(sweep.string());
    REQUIRE_MESSAGE(reader.has_value(), test::errorText(reader));
    CHECK(reader->layout().isCompressed);
    CHECK(reader->layout().frames == 12);
    CHECK(reader->layout().width == 200);
    auto stack = recon::readContourStack(truth, nullptr);
    REQUIRE_MESSAGE(stack.has_value(), test::errorText(stack));
    REQUIRE(stack->slices.size() == 12);
    acquire::Frame f;
    for (std::size_t k = 0; k < 12; ++k) {
      REQUIRE(reader->next(f).value());
      REQUIRE(f.hasPose);
      CHECK(f.pose.at(2, 3) == doctest::Approx(stack->slices[k].zMm));
    }
    CHECK_FALSE(std::filesystem::exists(dir / "torus.igs.mha.part.mhd"));
  }

  TEST_CASE("contessa phantom --random-phase renders the baseband model and records it") {
    const auto dir = test::scratchDir("cli-phantom-phase");
    const auto grid = dir / "grid.igs.mha", random = dir / "random.igs.mha";
    const std::string common = "phantom --shape tube-split --frames 2 --size 96x80 --seed 3 -o ";
    REQUIRE(runContessa(common + grid.string()).exitCode == 0);
    const auto r = runContessa(common + random.string() + " --random-phase");
    INFO(r.err);
    REQUIRE(r.exitCode == 0);
    auto a = acquire::SequenceReader::open(grid.string());
    auto b = acquire::SequenceReader::open(random.string());
    REQUIRE_MESSAGE(a.has_value(), test::errorText(a));
    REQUIRE_MESSAGE(b.has_value(), test::errorText(b));
    const auto* described = b->header().find("PhantomDescription");
    REQUIRE(described != nullptr);
    CHECK(described->value.find("random phases") != std::string::npos);
    CHECK(a->header().find("PhantomDescription")->value.find("random phases") == std::string::npos);
    acquire::Frame fa, fb;
    REQUIRE(a->next(fa).value());
    REQUIRE(b->next(fb).value());
    CHECK(fa.pose.at(2, 3) == doctest::Approx(fb.pose.at(2, 3)));
    CHECK(fa.pixels != fb.pixels);
  }

  TEST_CASE("contessa phantom rejects an unknown shape and bad sizes with exit 2") {
    const auto dir = test::scratchDir("cli-phantom-bad");
    auto r = runContessa("phantom --shape teapot -o " + (dir / "a.igs.mha").string());
    CHECK(r.exitCode == 2);
    CHECK(r.err.find("teapot") != std::string::npos);
    CHECK(r.err.find("prostate") != std::string::npos);
    r = runContessa("phantom --size 12by3 -o " + (dir / "a.igs.mha").string());
    CHECK(r.exitCode == 2);
    CHECK(r.err.find("--size") != std::string::npos);
  }

  TEST_CASE("contessa recover refuses a whole recording and a missing file") {
    const auto dir = test::scratchDir("cli-recover");
    const auto sweep = dir / "s.igs.mhd";
    REQUIRE(runContessa("phantom --frames 3 --size 64x64 -o " + sweep.string()).exitCode == 0);
    auto r = runContessa("recover " + sweep.string());
    CHECK(r.exitCode == 2);
    CHECK(r.err.find("complete") != std::string::npos);
    r = runContessa("recover " + (dir / "none.mhd").string());
    CHECK(r.exitCode == 2);
  }
}
