// contessa command line: dispatches the first word to one command (commands.hpp).
#include <cstdio>
#include <string>
#include <vector>

#include "apps/commands.hpp"

namespace {

constexpr const char* kUsage = R"(contessa — surfaces from parallel contours, slice by slice

usage:
  contessa recon (CONTOURS.json | STRUCTURES.dcm --roi NAME) -o SURFACE.{ply,stl,obj,vtk}
                 [--tolerance-mm MM] [--max-edge-mm MM] [--staircase-gap SPACINGS]
                 [--staircase-deviation SPACINGS] [--continuation-reach SPACINGS] [--keep-area] [--merge-overlaps]
                 [--stats-json FILE] [--repeat N] [--quiet]
  contessa segment SEQUENCE -o CONTOURS.json [--seed X,Y] [--mode ultrasound|threshold]
                   [--boundary region|radial]
                   [--window LO,HI] [--transform NAME] [--tracker TRACKER.mha] [--spacing-mm MM]
                   [--min-area-mm2 A] [--trend-band-mm MM] [--keep-shadows] [--median-window N]
                   [--no-refine] [--dynamic-range-db DB]
  contessa phantom --shape prostate|tube-split|torus -o SWEEP.igs.mha [--truth CONTOURS.json]
                   [--seed N] [--frames N] [--size WxH] [--pixel-mm MM] [--compress]
  contessa render SURFACE -o IMAGE.png [--backend egl|osmesa] [--size WxH]
                  [--view iso|front|side|top] [--wireframe] [--contours CONTOURS.json]
  contessa recover RECORDING.mhd      (finish a recording cut off by a crash)
  contessa --help

Exit codes: 0 success, 2 bad input (the message says what and where), 3 device error
(render: no EGL and no OSMesa). The commands replay, live and devices of the design are not in
this build yet (see README, "Status"). A .dcm without --roi lists its structures.
)";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  if (command == "recon") return contessa::app::runRecon(args);
  if (command == "recover") return contessa::app::runRecover(args);
  if (command == "phantom") return contessa::app::runPhantom(args);
  if (command == "segment") return contessa::app::runSegment(args);
  if (command == "render") return contessa::app::runRender(args);
  for (const char* planned : {"replay", "live", "devices"}) {
    if (command == planned) {
      std::fprintf(stderr, "contessa: '%s' is not in this build yet (see README, \"Status\")\n",
                   command.c_str());
      return 2;
    }
  }
  std::fprintf(stderr, "contessa: unknown command '%s'\n\n%s", command.c_str(), kUsage);
  return 2;
}
