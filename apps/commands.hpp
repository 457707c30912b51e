// contessa command line — one function per command (cmd_<name>.cpp). Each returns the
// process exit code (DESIGN.md: 0 ok, 2 bad input, 3 device error, 4 budget missed) and
// prints its own messages.
#pragma once

#include <string>
#include <vector>

namespace contessa::app {

/// `contessa recon (IN.json | STRUCTURES.dcm --roi NAME) -o OUT.{ply,stl,obj,vtk}
/// [--tolerance-mm MM] [--max-edge-mm MM] [--staircase-gap SPACINGS]
/// [--staircase-deviation SPACINGS] [--merge-overlaps] [--stats-json FILE] [--repeat N] [--quiet]`
int runRecon(const std::vector<std::string>& args);

/// `contessa phantom --shape NAME -o SWEEP.igs.mha [--truth CONTOURS.json] [--seed N]
/// [--frames N] [--size WxH] [--pixel-mm MM] [--compress] [--quiet]`
int runPhantom(const std::vector<std::string>& args);

/// `contessa segment SEQUENCE -o CONTOURS.json [--seed X,Y] [--mode ultrasound|threshold]
/// [--boundary region|radial]
/// [--window LO,HI] [--transform NAME] [--tracker TRACKER.mha] [--spacing-mm MM]
/// [--min-area-mm2 A] [--trend-band-mm MM] [--keep-shadows] [--quiet]`: frames are aligned to
/// the first frame's plane (z normal to it), segmented in order (each slice the prior of the
/// next, each tracked part held within --trend-band-mm of its trend: SegmentOptions::trendBandMm,
/// 0 turns it off; --keep-shadows: SegmentOptions::dropShadows false, for targets with parts
/// stacked along the beam;
/// the sweep's first four slices and the frames just before them segmented again backwards
/// once later ones are known: SweepSegmenter) and
/// written as a contour stack.
int runSegment(const std::vector<std::string>& args);

/// `contessa render SURFACE -o IMAGE.png [--backend egl|osmesa|auto] [--size WxH]
/// [--view iso|front|side|top] [--wireframe] [--contours CONTOURS.json] [--samples N] [--quiet]`:
/// the surface shaded off-screen (gl/), the camera fitted to it. Exit 2 for a bad or empty
/// surface file, 3 when neither EGL nor OSMesa gives a context.
int runRender(const std::vector<std::string>& args);

/// `contessa recover RECORDING.mhd`: finishes a recording a crash cut off (acquire's
/// recoverRecording) so PLUS, 3D Slicer and contessa read it.
int runRecover(const std::vector<std::string>& args);

}  // namespace contessa::app
