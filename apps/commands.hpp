// contessa command line — one function per command (cmd_<name>.cpp). Each returns the
// process exit code (DESIGN.md: 0 ok, 2 bad input, 3 device error, 4 budget missed) and
// prints its own messages.
#pragma once

#include <string>
#include <vector>

namespace contessa::app {

/// `contessa recon (IN.json | STRUCTURES.dcm --roi NAME) -o OUT.{ply,stl,obj,vtk}
/// [--tolerance-mm MM] [--stats-json FILE] [--repeat N] [--quiet]`
int runRecon(const std::vector<std::string>& args);

/// `contessa phantom --shape NAME -o SWEEP.igs.mha [--truth CONTOURS.json] [--seed N]
/// [--frames N] [--size WxH] [--pixel-mm MM] [--compress] [--quiet]`
int runPhantom(const std::vector<std::string>& args);

/// `contessa recover RECORDING.mhd`: finishes a recording a crash cut off (acquire's
/// recoverRecording) so PLUS, 3D Slicer and contessa read it.
int runRecover(const std::vector<std::string>& args);

}  // namespace contessa::app
