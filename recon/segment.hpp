// contessa::recon — frame segmentation: one 8-bit ultrasound (or CT-like) frame in, the
// target's closed contours in mm out, in the plane z = const that the frame's pose puts it in.
// The method and its measurements are at the top of segment.cpp; OpenCV stays inside
// segment*.cpp. Helpers: segment_frame.hpp (pose checks, work grid), segment_contour.hpp (marching
// squares), segment_radial.hpp (radial edge paths), segment_image.hpp (image files, masks,
// Dice), segment_synthetic.hpp (B-mode test frames).
#pragma once

#include <memory>
#include <optional>
#include <span>

#include "platform/error.hpp"
#include "platform/image_view.hpp"
#include "platform/mat4.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// How Segmenter finds boundaries. Plain data; Segmenter::create() validates it. Sizes in mm
/// are in the image plane (the pose's x, y); sizes in px are pixels of the working image (the
/// frame shrunk by `downsample`); gray levels are the frame's 8-bit values.
struct SegmentOptions {
  enum class Mode {
    Ultrasound,  ///< one seeded target, tracked frame to frame through its prior shape
    Threshold,   ///< every region inside an intensity window; no seed, no state
  };
  Mode mode = Mode::Ultrasound;

  /// Ultrasound: how the target's boundary is found (both start from the seed's star, see
  /// segment.cpp).
  enum class Boundary {
    Region,  ///< a thresholded region within trackBandMm of the prior: splits, ends, holes;
             ///< for targets of one gray level (cysts, vessels, bladder, organs)
    Radial,  ///< each prior part's star-shaped path of strongest radial edges: for targets
             ///< with a textured inside or a bright rim (a fetal skull); parts never split
  };
  Boundary boundary = Boundary::Region;

  /// Ultrasound: a point inside the target in the first frame (after create() or reset()),
  /// in-plane mm (x, y of pose.apply(col, row, 0)). Default: the image centre.
  std::optional<Vec2> seedMm;

  /// Threshold: the inclusive intensity window in units of `windowBits`-bit values. A value v
  /// maps to the gray level g = v * 255 / (2^windowBits - 1) — the linear full-range mapping
  /// that stores a windowBits-bit frame as 8 bits (a 12-bit CT value 1250 is gray 77.8) — and
  /// a pixel of gray level p is inside when gLo - 0.5 < p < gHi + 0.5. With windowBits = 8
  /// the window is plain gray levels 0..255 (lo <= p <= hi). Needs 0 <= lo <= hi <= 2^bits - 1.
  int windowLo = 1250;
  int windowHi = 4095;
  int windowBits = 12;  ///< 8..16

  /// Tilt of the image plane out of z = const that segment() accepts (degrees, 0..10): the
  /// contours are then the x, y of pose.apply(col, row, 0) and take the z of the frame's
  /// centre. 0: only rounding noise (1e-6 rad).
  double maxTiltDeg = 0.0;

  /// Loops (outer boundaries and holes) enclosing less than this (mm^2, >= 0) are dropped.
  double minAreaMm2 = 2.0;

  /// Work on the frame shrunk by this whole factor (block averages: a first speckle
  /// reduction too, and 4x less work at 2); a remainder of rows or columns is cropped.
  /// 0: automatic (workGridOf in segment_frame.hpp) — 1 for Threshold; for Ultrasound cells of
  /// about 0.4 mm, the frame shrunk by 0.4 mm / its pixel size held within 1..2 (area
  /// averages where that is not whole): 2 for pixels of 0.2 mm and finer, 4/3 for 0.3 mm, 1 from
  /// 0.4 mm. Contours stay sub-pixel. 0..8.
  int downsample = 0;

  // ---- Ultrasound ----
  /// Median filter aperture (px, odd, 1 = none, <= 7): removes speckle spots, keeps steps.
  int medianKernelPx = 3;
  /// Gaussian smoothing after the median (px, 0..20): the level image boundaries are read from.
  double smoothSigmaPx = 1.5;
  /// First frame: the Gaussian is widened (up to 4 x smoothSigmaPx) until the level image's
  /// standard deviation inside and around the seed's star is below contrast / this, so
  /// coarse speckle or low contrast does not bridge the threshold; kept while tracking.
  /// 0: keep smoothSigmaPx.
  double minContrastToNoise = 6.0;
  /// The first frame assumes the disc of this radius around the seed lies inside the target:
  /// the star search starts outside it (mm, > 0). The seed marks the target: on a seeded frame
  /// only a region component that holds the seed's pixel or surrounds it (on its row to the
  /// left and right, on its column above and below) counts; none gives nothing and the next
  /// frame is seeded again, so a dark shadow or speckle pocket beside a target too small to
  /// show (a sweep starting at its tip) is not taken for it (Region boundary).
  double seedRadiusMm = 2.0;
  /// The first frame's star search reaches this far from the seed (mm, > seedRadiusMm).
  double maxRadiusMm = 30.0;
  /// First frame, when the seed's star reaches less than 2.5 seedRadiusMm above the seed
  /// (a small section: an organ's or a vessel's tip): each of its rays pointing down the
  /// beam (the image's rows run along it, depth growing with the row) reaches at most this
  /// many times as far as its mirror image pointing up (>= 0; 0: no limit). The acoustic
  /// shadow under a small hypoechoic tip is a column along the beam as dark as the tip, and a
  /// star around both reaches far further down than up; the band and the trend then held
  /// that leak through the sweep. A small target seeded nearer its top than 1 / (1 + ratio)
  /// of its height (half-way at 1) is cut on the first frame and regrown while tracking;
  /// larger stars are left alone, wherever the seed lies inside them. Measured over six
  /// phantom speckle draws per setting (README), against no limit: no capsule, tube Dice
  /// 0.742 -> 0.837 and surface Hausdorff 8.4 -> 4.2 mm; coarse PSF torus 9.3 -> 4.6 mm (at
  /// 1.5, the first value). 1 against 1.5 (2026-12-21): the lying torus's first section, a
  /// flat ellipse, took the top of its shadow at 1.5 (+84% area on two draws of six): torus
  /// surface Hausdorff 2.71 -> 2.09 mm at default settings, 2.95 -> 2.09 dense, 5.50 -> 4.24
  /// without a capsule, lower-contrast tube 3.01 -> 2.51 mm; but one lower-contrast torus
  /// draw in six (and one in ten unseen) is lost (its cut tip is not regrown: 4.7 -> 15.5 mm).
  double maxSeedDepthRatio = 1.0;
  /// Radial edges compare the mean gray level over this length inside a radius with that over
  /// this length outside (mm, > 0).
  double edgeWidthMm = 1.0;
  /// Least target/background difference (gray levels, >= 0): the seed's star must show a mean
  /// radial step of at least this, Region its inside/outside means, Radial each tracked
  /// part's path; below it there is no target (an empty result, not an error).
  double minContrast = 12.0;
  /// Region and Threshold: morphological opening radius (mm, >= 0; at most 32 px): cuts
  /// isthmuses and spurs thinner than twice it, removes specks.
  double openingRadiusMm = 0.5;
  /// Region and Threshold: morphological closing radius (mm, >= 0; at most 32 px): fills
  /// cracks narrower than twice it (Threshold: holes wider than 2 r survive).
  double closingRadiusMm = 0.0;
  /// How far (mm, > 0; Region at most 32 px) a boundary may move from the prior: the seed's
  /// star in the first frame, the previous frame's contours later.
  double trackBandMm = 3.0;
  /// Region and tracking: how much less of its band a star searched around a known loop may
  /// reach outward down the beam (the image's rows run along it, depth growing with the row):
  /// on a ray at angle theta from the rows' direction, the band x (1 - downBeamBandCut x
  /// max(0, sin theta)) — straight down 80% of it at 0.2, across and up the beam all of it,
  /// inward the whole band everywhere. The band is trackBandMm for a tracked part's star and
  /// refineBandMm for each part's refinement (the seeded frame's too; single images in Region
  /// mode: usgra mean Dice 0.508 -> 0.502, HC18 unchanged). Below a dark target lies its
  /// acoustic shadow, as dark as the target itself, and only the bottom interface's echo and
  /// capsule part them; where that echo breaks up (speckle, an interface tilted against the
  /// beam) the star stepped into the shadow by the whole band in one frame, and the band then
  /// followed the leak frame after frame. 0..1; 0: the same band on every ray. Measured (eighth
  /// 2026-12-21 session; median surface Hausdorff over draws 5-10, then over the ten unseen draws;
  /// 0 -> 0.2): default settings, prostate 1.10 -> 1.05 mm (unseen 1.22 -> 1.10), tube 1.44 -> 1.44
  /// (1.42 -> 1.35), torus 1.40 -> 1.31 (1.40 -> 1.40); lower contrast, prostate 1.38 -> 1.25 (1.86
  /// -> 1.79), tube 1.64 (1.43 -> 1.41), torus 1.93 -> 1.96 (1.85 -> 1.87); without a capsule,
  /// prostate 1.92 -> 1.81, torus 2.88 -> 2.72; coarse PSF, tube 2.67 -> 2.31. On the phantom's
  /// baseband model (randomPhase) without a capsule, tube 6.63 -> 4.19 mm (volume +16% ->
  /// +6.5%) and torus 10.3 -> 4.1 mm (+50% -> -10%); at default settings tube 1.47 -> 1.53
  /// (unseen 1.47 -> 1.34), the others within 0.03. 0.3 cut the default-setting distances a
  /// little further but broke two settings that met the target (dense torus 1.47 -> 1.56 mm,
  /// noisy prostate 1.44 -> 1.50) and the coarse-PSF torus (3.13 -> 3.59); 0.5 lost one unseen
  /// baseband torus sweep in ten (Dice 0.25: a leak on the frame before its split).
  double downBeamBandCut = 0.2;
  /// Region: after the region has decided the parts, each part's boundary is moved to the
  /// strongest radial edge within this distance of it (mm, >= 0; 0: the region's own
  /// threshold boundary). Parts not star-shaped about their centroid keep the region boundary.
  double refineBandMm = 2.0;
  /// Region: each part's boundary is moved towards the bright side by this many times the
  /// speckle size (mm; the image's own point-spread width, from its autocorrelation in the
  /// first frame). Under log compression a blurred dark-to-bright step reads nearer its dark
  /// side, by about the blur (measured on the phantom: 0.35 mm in the image, 0.17 mm more from
  /// the smoothing); 0 keeps the boundary where the edge was found. Frames whose gray levels
  /// are not skewed to the dark side as log-compressed speckle is are not moved (the HC18 and
  /// usgra images and the synthetic linear-speckle frames keep their numbers). 0..3. Measured
  /// with the shape prior (phantom speckle draws 5-10): prostate volume error -3.7% at 1, -2.3%
  /// at 1.5, -0.9% at 2 (Dice 0.963, 0.969, 0.974; branching tube -15.6%, -10.9%, -5.9%), but
  /// on the draws 1-6 and 11-16, which no setting was chosen on, 2 lets the boundary leak more
  /// (surface Hausdorff distance 1.46 -> 1.81 mm and 1.25 -> 1.38 mm at default settings,
  /// one draw of six lost), so 1 stays. Radial boundaries (bright rims) are never moved.
  double edgeShiftPerSpeckle = 1.0;
  /// Region: up to this many speckle sizes more where a part's boundary shows a bright rim
  /// (a capsule, a vessel wall): the first edgeWidthMm outside it brighter than the next 1.5
  /// edge widths (for a dark target; darker for a bright one). A rim pulls the found edge
  /// further inside than a plain step does (measured on the phantom: 0.54 mm inside with the
  /// 1 mm capsule, 0.17-0.30 mm without, before any shift). The extra shift grows from 0 where
  /// the rim ratio (rim over the step from inside to beyond the rim) is -0.2, as plain steps
  /// read, to all of it at 0 and above (the capsule reads 0.1-0.15). 0..3; 0: off. Measured
  /// over 18 speckle draws per setting: tube volume error -14.6% -> -5.7%, torus -14.7% ->
  /// -5.6%, prostate -3.7% -> -1.1%; sweeps without a capsule keep their numbers.
  double edgeRimShiftPerSpeckle = 1.0;
  /// Region: the contours returned are moved towards the bright side by this many more
  /// speckle sizes (0..1; 0: off) than the ones tracked — the next frame's prior, the band and
  /// the shape prior keep the boundary where edgeShiftPerSpeckle put it. The found boundary
  /// still sits a little inside a dark target (log-compressed, blurred step; the phantom's
  /// sections came out 0.1-0.15 mm small whatever their size, 5-12% of a 4 mm tube's area),
  /// and a larger edgeShiftPerSpeckle fed back into the tracking lets it leak (1.5: one of
  /// ten unseen lower-contrast prostate draws lost, 11 mm). The shift moves each star's
  /// radii (the contour traced again at that offset: loops that come within twice the shift
  /// merge, never cross); parts not star-shaped about their centroid and Radial boundaries are
  /// not moved. A dark target whose speckle is cut at gray 0 (low gain) reads a brighter mean,
  /// which lifts the threshold and undoes the bias: the shift fades out as the share of its
  /// inside at gray <= 2 rises from 5% to 25%. Measured in the README (six phantom speckle
  /// draws per setting, ten unseen): tube volume -5.8% -> -0.9%, torus -5.4% -> -1.3%.
  double reportShiftPerSpeckle = 0.5;
  /// Region, tracking: the shape prior across frames. A part followed one to one from the two
  /// frames before (one prior loop around its centre holding only it, one loop before that
  /// holding only the prior's centre) keeps each boundary radius within this distance (mm,
  /// >= 0) of the prior's, moved by the part's trend — each ray's sector area extrapolated
  /// linearly from those two frames (aligned by their centroids), smoothed over 34 degrees,
  /// at most trackBandMm outwards and inwards at most trackBandMm or twice the whole part's
  /// shrink (its area extrapolated), whichever is more — and by the part's displacement, fitted
  /// robustly to its refined edge (beyond this distance, at most trackBandMm). So a section
  /// shrinking towards an organ's tip cannot leak into a shadow beside it and a bright speckle
  /// cluster cannot bite a notch, while the boundary still moves this much a frame against the
  /// trend. The region's boundary is held to the same band before the edge is refined. A part split
  /// off a prior loop is capped instead (capSplitParts). Parts that merge, appear or are not
  /// star-shaped about their centroid are not bound. 0: off.
  /// Measured (six phantom speckle draws, prostate at default settings): surface Hausdorff
  /// distance 3.3 -> 1.2 mm; see segment.cpp.
  double trendBandMm = 1.0;
  /// Region, tracking: the shape prior's band also follows the part's uniform growth, fitted
  /// with its displacement (beyond trendBandMm, at most trackBandMm): a section growing or
  /// shrinking faster than the trend of the frames before (a trend read off frames that came
  /// out too small or too large) is not held to it. Measured over six phantom speckle draws
  /// per setting (README): no capsule, prostate Dice 0.870 -> 0.938, torus 0.66 -> 0.72;
  /// coarse point-spread function, tube 0.69 -> 0.81; default settings unchanged.
  bool trendFollowsGrowth = true;
  /// Region, tracking, with trendBandMm > 0: a part split off a prior loop that holds other
  /// parts' centres too (its trend unknown) keeps each radius about its centroid within
  /// trendBandMm beyond that loop's; it may shrink freely. Otherwise only trackBandMm holds it,
  /// and the new part leaks into the shadow under it. Measured over six phantom speckle draws
  /// per setting (README): torus surface Hausdorff 2.92 -> 2.71 mm median (worst draw 4.7 ->
  /// 3.1 mm), ten unseen draws 3.54 -> 2.42 mm; no-capsule tube 4.24 -> 3.31 mm.
  bool capSplitParts = true;
  /// Region, tracking, with trendBandMm > 0: a part whose region holds the centroids of two or
  /// more prior loops (sections that merged; no trend) keeps each radius about its centroid
  /// within trendBandMm beyond the farthest of those loops' (rays that meet none of them, across
  /// the closed gap, are free); it may shrink freely. Otherwise only trackBandMm holds it, and
  /// where the bottom echo breaks up under one of the merging sections the merged part took
  /// the shadow below and held it to the sweep's end. Measured over six phantom speckle draws
  /// per setting and ten unseen (README, ninth 2026-12-21 session): baseband torus without a
  /// capsule 3.71 -> 3.24 mm, unseen baseband torus worst draw 4.65 -> 3.74 mm, coarse-PSF
  /// torus worst of the other draws 5.12 -> 4.41; nothing else moved by more than 0.06 mm.
  bool capMergedParts = true;
  /// Region, tracking, with trendBandMm > 0: a part that came nearer another one since the
  /// frame before (the least distance between their prior loops shrank) is not predicted to
  /// retreat on the rays within 80 degrees of the way to the other part (its trend there is
  /// at least 0). Two sections about to merge grow towards each other ever faster (the lying
  /// torus's inner sides, 2.1 mm a slice before the merge); a tip the refined edge misses on
  /// one frame otherwise reads as a retreat, which the trend then carried on (a notch growing
  /// three slices into the merge). Measured over six phantom speckle draws per setting and
  /// ten unseen (README, 2026-12-21).
  bool trendKeepsApproach = true;
  /// Region, tracking, with trendKeepsApproach: on those same rays towards the part it came
  /// nearer, the shape prior's band reaches up to twice the gap's closing since the frame
  /// before (the least distance between the two prior loops less that between the older
  /// frame's) beyond the prior's radius, at most this far (mm, >= 0; 0: off), where the trend
  /// plus trendBandMm reaches less. Two sections about to merge approach ever faster (the lying
  /// torus's inner sides: the gap closes 0.7, 2.1, 2.5 mm on the last three slices before the
  /// merge), so the trend read off the two frames before lags and the band bit the inner
  /// tips 1-2.5 mm short on the last two slices, where the surface's largest distance then sat.
  /// Tied to the closing, a gap that barely narrows (mid-sweep) gets nothing more. Measured
  /// over six phantom speckle draws per setting and ten unseen (README, first 2026-12-22
  /// session): torus median surface Hausdorff, baseband 1.77 -> 1.52 mm (unseen 1.77 -> 1.63),
  /// lower contrast 1.96 -> 1.64, coarse PSF 2.98 -> 2.83, default 1.31 (unseen 1.40 -> 1.25).
  double approachReachMm = 2.0;
  /// Ultrasound, the second pass over a sweep (refineSweep), its last step: an outer contour
  /// whose convex hull exceeds its area by at most this share of it becomes that hull
  /// (fillShallowConcavities: bites of bright speckle into a section, which the tracking
  /// carries on for a few frames; the waist of a section about to split is filled too while
  /// its hull exceeds it by less than this, see segment_concavity.cpp). 0..1; 0:
  /// off. Not used by segment() and segmentWithPrior() themselves. Measured in the README
  /// ("Shallow concavities filled"): six phantom draws per setting, ten unseen.
  double concavityFillShare = 0.05;
  /// Ultrasound, the second pass over a sweep (refineSweep), after the concavity fill: each
  /// slice of a dark target is moved to the edge level of its frame, in the share
  /// edgeLevelRimDb gives (readEdgeLevel: the
  /// boundary where the gray profile across it is the log of the mean of the two sides' echo
  /// powers, which the strongest gradient misses by more the higher the contrast). This is
  /// the dB span of the gray ramp 0..255 (the scanner's dynamic range setting; the phantom's
  /// is 50); 0: off. 0 or 10..200. Not used by segment() and segmentWithPrior() themselves.
  /// Measured in the README ("The edge level"): six phantom draws per setting, ten unseen.
  double edgeLevelRangeDb = 50.0;
  /// Ultrasound, the edge level (refineSweep's step 5): the sweep's median rim
  /// (EdgeLevelReading::rimDb, the bright level over the plateau beyond it, dB) at and above
  /// which each slice is moved all the way to its edge level; from half of it down to none
  /// (edgeLevelWeight). Without a bright rim the bright level is the largest value of a noisy
  /// speckle plateau, above its mean, and the level reads outwards: measured on the phantom
  /// with speckle contrast only (no capsule, specular echoes or shadows) at -10 dB, tube and
  /// torus volumes +11.8% / +10.8% with the level against +2.3% / +2.3% without it. Chosen
  /// on the bench (README "The edge level only where the boundary shows a rim"): 2.4 left
  /// the -20 dB tube (capsule rims from 2.39 dB) a part of its level; 2.0 moves every capsule
  /// sweep measured all the way but some coarse-PSF ones (rims 1.8-2.8 dB). dB; 0: every
  /// sweep moved all the way. 0..20.
  double edgeLevelRimDb = 2.0;
  /// Region, tracking: two parts whose gap reads as target — at least this share (0..1; 0:
  /// off) of the samples on the segment between their centres that lie outside both stars,
  /// on three lines 1 px apart — are joined: the closing of their two stars by a disc of
  /// three trackBandMm (at most 32 px) joins the band and the envelope, so the region takes
  /// the gap as one part. Sections merge faster than any band follows: the lying torus's
  /// two sections, 6.4 mm apart on one slice, are one with a 4.4 mm waist on the next
  /// (1.33 mm on), and the region, held to the band around the prior, merged them a slice late
  /// with a notch where the gap had been. A gap of tissue reads as target on few samples
  /// (the torus's before the merge: 12-29%; on the merge slice: all). Measured in the README.
  double mergeGapShare = 0.7;
  /// Region: least fraction (0..1] of a candidate region that must lie inside the prior for
  /// it to continue the target.
  double minPriorOverlap = 0.2;
  /// Region: how fast (0..1) the threshold follows the means inside and around the prior
  /// (0: keep the first frame's); it moves only while those still differ by minContrast.
  double thresholdAdaptRate = 0.5;
  /// Region: drop acoustic shadows. The beam runs down the image's rows, and a bright
  /// interface darkens the tissue below it as much as a hypoechoic target: a region component
  /// that starts below another one's centre, within 2 mm of its bottom, and shares at least
  /// half its columns is taken for that component's shadow. A target with parts stacked along
  /// the beam less than 2 mm apart loses the lower ones (set false for such targets).
  /// Measured over 18 phantom speckle draws per setting: torus Dice 0.72 -> 0.81 at default
  /// settings, coarse point-spread function tube 0.57 -> 0.73 (with the seed rule above).
  bool dropShadows = true;
  /// Region: fill the target's holes (organs, heads and vessels have none; speckle pockets
  /// would be holes otherwise). Threshold mode always keeps holes.
  bool fillHoles = true;
  /// Ultrasound, tracking: a target tracked over several frames that vanishes while its last
  /// section still holds at least this share of the largest section of that run (net area)
  /// is lost, not ended (Phase::Lost): each later frame, up to eight, is segmented as if it
  /// followed that last slice (every part of it the prior; with Region boundaries each free to
  /// search from its centroid, as on a track's first frames, at about that frame's cost), and
  /// what it finds counts only where the stars its region grew from keep 0.6 of the seeded
  /// step (speckle where the target was can pass the tracking's weaker test; measured on
  /// Region boundaries); found, it is tracked from there, and lost again should it vanish
  /// within three frames; not found on eight (over all its comebacks), it has ended. An organ
  /// ends by shrinking to its tip (a domed end's last section at 1.5 mm spacing holds well
  /// under half of the largest); a section that vanishes at full size is a probe lifted off
  /// the skin, a blanked or dropped frame, or a tracking failure, after which the rest of the
  /// sweep would otherwise be empty. One that vanishes smaller ends the target
  /// (Phase::Ended). 0..1; 0: every such target ends (`contessa segment --lost-share`).
  /// Measured on the phantom (draws 5-10, frames 9-11 blanked; README "A target lost
  /// mid-sweep"): found again on the next frame, mean Dice of the frames after the gap 0.98 /
  /// 0.95 / 0.94 (gland, tube, torus), against nothing after the gap with 0; every bench
  /// sweep without a blank the same but rows lost either way (bright organs).
  double lostAreaShare = 0.5;
};

/// Segments a sweep frame by frame: the first frame (after create() or reset()) is seeded,
/// each later one is guided by the previous frame's contours (the prior shape), so a target
/// that splits yields several contours and one that ends yields none.
///
/// Ultrasound state: Seeking (nothing found yet: each frame is seeded afresh), Tracking (the
/// previous frame gave contours: they are the prior), Lost (a tracked target vanished at
/// nearly full size, SegmentOptions::lostAreaShare: each frame is segmented with its last
/// contours as the prior, and the threshold and polarity it was tracked with are kept for
/// segmentWithPrior; found again, Tracking, and Lost again should it vanish within three
/// frames), Ended (a tracked target vanished as a tip does, or a lost one was not found on
/// eight frames searched: every frame gives an empty result until reset()). Frames of a sweep may
/// differ in size and in their in-plane pose: the prior is carried in mm. Threshold mode is
/// stateless.
///
/// Thread rules: one thread at a time per Segmenter (it keeps scratch buffers); separate
/// Segmenters may run concurrently. Move-only (a moved-from Segmenter may only be destroyed
/// or assigned). Memory: buffers are sized by the first frame and reused by later frames of
/// that size; OpenCV's filters still make small internal allocations (about 80 a frame for
/// Region, 16 for Radial, 29 for Threshold).
class Segmenter {
 public:
  enum class Phase { Seeking, Tracking, Lost, Ended };

  /// Validates the options; buffers are sized by the first frame. Errors: BadInput naming
  /// the first out-of-range option.
  [[nodiscard]] static Expected<Segmenter> create(const SegmentOptions& options);

  Segmenter(Segmenter&&) noexcept;
  Segmenter& operator=(Segmenter&&) noexcept;
  ~Segmenter();

  /// Segments one frame. `image` is borrowed for the call only; `pose` maps pixel (col, row,
  /// 0) to mm and must put the image in a plane z = const (third row (0, 0, *, z); see
  /// maxTiltDeg). Returns zMm = that z (of the frame's centre) and the closed (last point not
  /// repeated), simple, sub-pixel contours in mm (x, y of pose.apply(col, row, 0)), none enclosing
  /// less than minAreaMm2; holes are separate contours, in any orientation; contours of one result
  /// neither cross nor touch. No target (all black, nothing at the seed, target ended) is an empty
  /// result, not an error. The result becomes the prior of the next call (Ultrasound). Cost on one
  /// thread, 640 x 480: about 1.6 ms tracking and 2.1-2.7 ms seeding for Region, 0.5-0.8
  /// and 1.4-1.9 ms for Radial (bench/segment_bench.cpp, medians on a shared 2-core machine).
  /// Errors (state unchanged): BadInput for a null or zero-size image, a stride < width, a
  /// side over 16384 px, a non-finite or singular pose, a tilted pose (the message gives the
  /// tilt in degrees), or a seed outside the frame; an OpenCV failure is an error, not a throw.
  [[nodiscard]] Expected<SliceContours> segment(ImageView image, const Mat4& pose);

  /// As segment(image, pose), writing into `out` (its polygons' memory is reused frame after
  /// frame). On error `out` is unchanged — except after an internal OpenCV failure or
  /// exhausted memory (BadInput too; not expected for checked input), which leave it empty.
  [[nodiscard]] Expected<void> segment(ImageView image, const Mat4& pose, SliceContours& out);

  /// Segments `image` as a tracked Ultrasound frame whose prior is `priorMm` (the contours of
  /// the neighbouring slice as trackedContours() gave it, in mm of that slice's plane) and
  /// `olderMm` (those of the slice beyond it, for the shape prior's trend; may be empty),
  /// leaving this segmenter's own tracking state (phase, prior, threshold) as it was: for
  /// revising a sweep's first frames backwards once later ones are known — the seeded first
  /// frame at an organ's tip is the hardest (see contessa segment). Needs a segmenter that
  /// has seen a target (the threshold and polarity come from it): in phase Seeking, or with
  /// an empty prior, `out` is cleared and nothing else happens. Errors and costs as segment().
  [[nodiscard]] Expected<void> segmentWithPrior(ImageView image, const Mat4& pose,
                                                std::span<const Polygon> priorMm,
                                                std::span<const Polygon> olderMm,
                                                SliceContours& out);

  /// The last segment() or segmentWithPrior() call's contours as found, before
  /// reportShiftPerSpeckle moved the result: what Ultrasound tracks (the next frame's prior),
  /// and the priors to give segmentWithPrior. Equal to that result when nothing was moved;
  /// empty when that result is (and in Threshold mode). After a call that returned an error
  /// (state unchanged) it is the last successful call's. The span is valid until the next
  /// call on this segmenter.
  [[nodiscard]] std::span<const Polygon> trackedContours() const;

  /// Forgets the prior: the next frame is seeded again (Phase::Seeking). Keeps the buffers.
  void reset();

  /// Where the Ultrasound state machine stands (always Seeking in Threshold mode).
  [[nodiscard]] Phase phase() const;

  /// The options this segmenter was created with.
  [[nodiscard]] const SegmentOptions& options() const;

 private:
  struct Impl;
  explicit Segmenter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Sets how many worker threads OpenCV may use inside segment(), for the whole process
/// (cv::setNumThreads): 1 keeps every filter on the calling thread — the setting for a
/// real-time thread and for one-thread timings; 0 or less restores OpenCV's default. Call it
/// from one thread before segmenting.
void setSegmentationThreads(int count);

}  // namespace contessa::recon
