// contessa::recon — a segmented sweep's second pass: each frame segmented again with its slice,
// filtered across slices, as its prior (refineSweep). Used by `contessa segment` and the
// acquisition bench; the method and its measurements are in segment_refine.cpp.
#pragma once

#include <span>

#include "platform/error.hpp"
#include "recon/geometry.hpp"
#include "recon/segment.hpp"
#include "recon/segment_edge_level.hpp"
#include "recon/segment_sweep.hpp"
#include "recon/slice_median.hpp"

namespace contessa::recon {

/// Refines a sweep that `segmenter` (Ultrasound mode) has just segmented frame by frame:
/// `slices[k]` is frame k's result (no contours where it gave none), `frames[k]` that frame.
///  1. `slices` is filtered across slices (medianAcrossSlices with `median`).
///  2. Every slice with contours except the sweep's first and last one is segmented again from
///     its frame with the filtered slice as its prior, and as the frame before that too
///     (Segmenter::segmentWithPrior): the band, the region and the edge are found afresh
///     around a prior that its neighbours on both sides agree on, and the shape prior holds each
///     radius within trendBandMm of it (moved and grown as the edge shows). A frame that then
///     gives nothing keeps its filtered slice; the first and last slices keep theirs (no
///     neighbour on one side filtered them) up to step 4.
///  3. The result is filtered across slices again.
///  4. Shallow concavities are filled (fillShallowConcavities with the segmenter's
///     SegmentOptions::concavityFillShare; 0: off): a bite of bright speckle into a section.
///  5. Each slice with contours reads its frame's edge level (readEdgeLevel with the
///     segmenter's SegmentOptions::edgeLevelRangeDb, maxTiltDeg, minAreaMm2 and minContrast;
///     0 dB: off): where a dark target's boundary lies on the log-compressed gray profile
///     across it, whatever the contrast. Each slice read is then moved by its distance times
///     the sweep's share, edgeLevelWeight of the median of the slices' rims and
///     SegmentOptions::edgeLevelRimDb (offsetSliceRegion): all of it where the boundary shows a
///     bright rim (a capsule, specular echoes), none below half of edgeLevelRimDb (most sweeps
///     of plain speckle). Slices of a bright target are left alone.
/// Slices without contours stay empty; z is kept. The priors given are the slices as written
/// (SegmentOptions::reportShiftPerSpeckle already applied), not as tracked: that is how it was
/// measured (segment_refine.cpp). The segmenter's phase, prior and threshold are left as they
/// were (it should be the one that segmented the sweep: its threshold and polarity are used);
/// its trackedContours() then give the last frame segmented again. The first and last entries
/// of the spans are taken as the sweep's ends. In Threshold mode only step 1 and the size
/// check run; with fewer than two slices with contours, steps 1, 4 and 5.
///
/// Errors: BadInput when `frames` and `slices` differ in size or a slice with contours has a
/// frame without pixels or with fewer or more than width x height of them (naming the frame:
/// every slice with contours needs its frame, the ends included), and a segmentation error,
/// with the frame's index — the slices then hold step 1's result, every one usable; an
/// edge-level error (a pose framePlane refuses), with the frame's index — the slices then hold
/// step 4's result. Units mm; both spans are borrowed
/// for the call, `slices` modified in place. One thread at a time per segmenter (as Segmenter);
/// allocates (not for a real-time thread: run it after the sweep). Cost: one more segmentation per
/// slice, two filters, and the edge level's profiles (about 60 samples per boundary point).
[[nodiscard]] Expected<void> refineSweep(Segmenter& segmenter, std::span<const KeptFrame> frames,
                                         std::span<SliceContours> slices,
                                         const SliceMedianOptions& median = {});

/// The options refineSweep's step 5 gives readEdgeLevel (and minAreaMm2 to offsetSliceRegion)
/// for a segmenter made with `o`:
/// rangeDb = edgeLevelRangeDb, maxTiltDeg, minAreaMm2, and minStepGray = minContrast. Pure.
[[nodiscard]] EdgeLevelOptions edgeLevelOptionsOf(const SegmentOptions& o);

/// The share of each slice's edge-level distance refineSweep's step 5 applies for a sweep
/// whose slices' median rim is `rimDb` (EdgeLevelReading::rimDb): 0 up to half of
/// `fullRimDb`, rising linearly to 1 at `fullRimDb` and above (SegmentOptions::edgeLevelRimDb;
/// <= 0: always 1). A NaN rimDb gives 0, a NaN or infinite fullRimDb 1 (no gate read). Pure.
[[nodiscard]] double edgeLevelWeight(double rimDb, double fullRimDb);

}  // namespace contessa::recon
