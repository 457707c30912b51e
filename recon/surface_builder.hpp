// contessa::recon — the incremental surface (DESIGN.md "Incremental surface").
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "platform/error.hpp"
#include "recon/cap.hpp"
#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"
#include "recon/tile.hpp"

namespace contessa::recon {

/// Settings of a reconstruction.
struct SurfaceOptions {
  double toleranceMm = 0.3;  ///< tessellation tolerance (every input point within it)
  /// Cap height as a fraction of the spacing to the neighbouring slice (see cap.hpp).
  double capHeightFraction = 0.5;
  /// Cap height (mm) while the stack has a single slice (no spacing known yet).
  double singleSliceCapMm = 1.0;
  TileOptions tile;
  CapOptions cap;
  std::size_t expectedSlices = 0;  ///< reserve for this many slices up front (0: grow)
};

/// Builds a closed surface one slice at a time. At any moment mesh() is closed: the ends carry
/// caps, and the top cap is replaced by the next slice's band and a new cap.
///
/// Mesh layout (what lets a slice cost the same whatever the mesh size): vertices are
/// [slice 0][bottom cap][slice 1]...[slice k][top cap]; strips are [bottom cap][band 0-1]...
/// [band k-1 - k][top cap]; fans are [bottom cap][band fans...][top cap] and loose triangles
/// [bottom cap][top cap]. The top cap is
/// always last, so removing it is a truncation. replaceSlice appends the re-tiled bands and
/// leaves the old ones as cleared ranges (runs of kRestart) and the old vertices unreferenced;
/// compact() removes them.
///
/// Scope: one contour per slice (issue 3 brings several, holes and branching); addSlice
/// rejects other counts with ErrorCode::Unsupported. Contours must be simple polygons (use
/// checkContour / the stack reader); any orientation.
///
/// Thread rules: one thread at a time (not internally synchronised). mesh() is valid until
/// the next addSlice/replaceSlice.
class SurfaceBuilder {
 public:
  explicit SurfaceBuilder(SurfaceOptions options = {});

  /// Adds a slice above the current top (zMm strictly greater than the last slice's) and
  /// returns what changed. Cost is proportional to the new slice's points, never to the mesh.
  /// Errors (BadInput/Unsupported, mesh unchanged): z not above the last slice or not finite,
  /// not exactly one contour, fewer than 3 points, non-finite coordinates.
  [[nodiscard]] Expected<MeshDelta> addSlice(const SliceContours& slice);

  /// Replaces slice `index` (e.g. re-segmented); its z must stay strictly between its
  /// neighbours. Re-tiles only the bands touching it (and the caps next to it).
  [[nodiscard]] Expected<MeshDelta> replaceSlice(std::size_t index, const SliceContours& slice);

  /// The current closed mesh (may hold cleared ranges after replaceSlice; see compact()).
  [[nodiscard]] const StripMesh& mesh() const { return mesh_; }

  [[nodiscard]] std::size_t sliceCount() const { return slices_.size(); }

  /// The tessellated contour of a slice (CCW, mm, in plane zMm). Valid until the next change.
  [[nodiscard]] const std::vector<Vec2>& tessellated(std::size_t slice) const {
    return slices_[slice].tess;
  }
  [[nodiscard]] double sliceZ(std::size_t slice) const { return slices_[slice].zMm; }

  /// Total repeated ("swap") indices in the live band strips.
  [[nodiscard]] std::size_t swapCount() const;

 private:
  struct SliceRecord {
    double zMm = 0.0;
    std::vector<Vec2> tess;        // tessellated, CCW
    std::uint32_t firstVertex = 0; // mesh index of tess[0]
    IndexRange bandBelow;          // strip range of the band (slice-1, slice); empty for 0
    IndexRange bandBelowFans;      // its fans (runs where one vertex reaches many)
    std::size_t swapsBelow = 0;
  };
  struct CapRecord {
    IndexRange vertices, strips, fans, triangles;
  };

  Expected<void> prepare(const SliceContours& slice, std::size_t index, SliceRecord& rec);
  void appendSliceVertices(SliceRecord& rec, MeshDelta& d);
  void appendBand(std::size_t lower, MeshDelta& d);
  CapRecord appendCapFor(std::size_t slice, bool top, MeshDelta& d);
  void beginDelta(MeshDelta& d, bool dropTopCap) const;
  double capHeight(std::size_t slice, bool top) const;

  SurfaceOptions options_;
  StripMesh mesh_;
  std::vector<SliceRecord> slices_;
  CapRecord bottomCap_, topCap_;
  TileScratch scratch_;
  BandTiling tiling_;
  std::vector<Vec2> work_;
  std::vector<std::uint32_t> tessIdx_;
};

/// Batch reconstruction: a loop of addSlice over the stack. Errors name the slice.
[[nodiscard]] Expected<StripMesh> reconstruct(const ContourStack& stack, const SurfaceOptions& options);

}  // namespace contessa::recon
