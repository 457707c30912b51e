// `contessa phantom`: a simulated stepper sweep recorded as a PLUS sequence file, with its
// ground-truth contours.
#include <cstdio>
#include <filesystem>

#include "acquire/sequence_writer.hpp"
#include "apps/cli_args.hpp"
#include "apps/commands.hpp"
#include "phantom/phantom.hpp"
#include "recon/contour_stack_io.hpp"

namespace contessa::app {
namespace {

int report(const Error& e) {
  std::fprintf(stderr, "contessa phantom: %s\n", e.message.c_str());
  return exitCodeFor(e);
}

}  // namespace

int runPhantom(const std::vector<std::string>& argv) {
  auto parsed = parseArgs(
      argv, {"--shape", "-o", "--out", "--truth", "--seed", "--frames", "--size", "--pixel-mm"},
      {"--compress", "--random-phase", "--quiet"});
  if (!parsed) return report(parsed.error());
  const Args& args = *parsed;
  if (!args.positional.empty())
    return report(Error{ErrorCode::BadInput, "unexpected argument '" + args.positional[0] + "'"});
  auto out = args.get("-o");
  if (!out) out = args.get("--out");
  if (!out) return report(Error{ErrorCode::BadInput, "missing -o SWEEP.igs.mha"});
  phantom::PhantomOptions o;
  // A 70 x 58 mm field at 0.2 mm: the prostate-like gland (52 x 32 mm) at its true size.
  o.width = 352;
  o.height = 288;
  if (auto s = args.get("--shape")) o.shape = *s;
  if (auto s = args.get("--seed")) {
    auto v = parseNumber(*s, "--seed", 0, 9007199254740991.0);
    if (!v) return report(v.error());
    o.seed = static_cast<std::uint64_t>(*v);
  }
  if (auto s = args.get("--frames")) {
    auto v = parseNumber(*s, "--frames", 1, 10000);
    if (!v) return report(v.error());
    o.frames = static_cast<std::size_t>(*v);
  }
  if (auto s = args.get("--pixel-mm")) {
    auto v = parseNumber(*s, "--pixel-mm", 0.01, 5.0);
    if (!v) return report(v.error());
    o.pixelMm = *v;
  }
  if (auto s = args.get("--size")) {
    auto size = parseSize(*s, "--size", 8192);
    if (!size) return report(size.error());
    o.width = size->width;
    o.height = size->height;
  }
  o.bmode.randomPhase = args.has("--random-phase");
  auto source = phantom::PhantomSource::open(o);
  if (!source) return report(source.error());
  acquire::SequenceWriterOptions wo;
  wo.compress = args.has("--compress");
  wo.globalFields = {{"UltrasoundImageOrientation", "MF"},
                     {"PhantomDescription", source->describe()}};
  if (auto made = ensureParent(*out); !made) return report(made.error());
  auto writer = acquire::SequenceWriter::open(*out, o.width, o.height, wo);
  if (!writer) return report(writer.error());
  acquire::Frame frame;
  for (;;) {
    auto got = source->next(frame);
    if (!got) return report(got.error());
    if (!*got) break;
    if (auto w = writer->append(frame); !w) return report(w.error());
  }
  if (auto c = writer->close(); !c) return report(c.error());
  if (auto t = args.get("--truth")) {
    if (auto w = recon::writeContourStack(source->truth(), *t); !w) return report(w.error());
  }
  if (!args.has("--quiet")) {
    std::printf("%s -> %s%s\n", source->describe().c_str(), out->c_str(),
                args.get("--truth") ? (" (truth: " + *args.get("--truth") + ")").c_str() : "");
  }
  return 0;
}

}  // namespace contessa::app
