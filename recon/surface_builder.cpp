#include "recon/surface_builder.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "recon/contour_ops.hpp"
#include "recon/tessellate.hpp"

namespace contessa::recon {
namespace {

IndexRange rangeFrom(std::size_t keep, std::size_t before, std::size_t after) {
  return IndexRange{keep + before, keep + after};
}

}  // namespace

SurfaceBuilder::SurfaceBuilder(SurfaceOptions options) : options_(std::move(options)) {
  if (options_.expectedSlices > 0) slices_.reserve(options_.expectedSlices);
}

std::size_t SurfaceBuilder::swapCount() const {
  std::size_t s = 0;
  for (const SliceRecord& r : slices_) s += r.swapsBelow;
  return s;
}

Expected<void> SurfaceBuilder::prepare(const SliceContours& slice, std::size_t index,
                                       SliceRecord& rec) {
  const std::string where = "slice " + std::to_string(index);
  if (!std::isfinite(slice.zMm)) return fail(ErrorCode::BadInput, where + ": z is not finite");
  if (slice.contours.size() != 1) {
    return fail(ErrorCode::Unsupported,
                where + " has " + std::to_string(slice.contours.size()) +
                    " contours; this build reconstructs exactly one contour per slice "
                    "(several contours, holes and branching are issue 3)");
  }
  work_.assign(slice.contours[0].points.begin(), slice.contours[0].points.end());
  for (std::size_t i = 0; i < work_.size(); ++i) {
    if (!std::isfinite(work_[i].x) || !std::isfinite(work_[i].y)) {
      return fail(ErrorCode::BadInput,
                  where + ", contour 0, point " + std::to_string(i) + ": not a finite number");
    }
  }
  removeRepeatedPoints(work_);
  if (work_.size() < 3) {
    return fail(ErrorCode::BadInput, where + ", contour 0: fewer than 3 distinct points");
  }
  if (signedArea(work_) < 0.0) std::reverse(work_.begin(), work_.end());
  tessellateIndices(work_, options_.toleranceMm, tessIdx_);
  rec.zMm = slice.zMm;
  rec.tess.clear();
  rec.tess.reserve(tessIdx_.size());
  for (std::uint32_t i : tessIdx_) rec.tess.push_back(work_[i]);
  return {};
}

void SurfaceBuilder::beginDelta(MeshDelta& d, bool dropTopCap) const {
  if (dropTopCap) {
    d.keepVertices = topCap_.vertices.begin;
    d.keepStrips = topCap_.strips.begin;
    d.keepFans = topCap_.fans.begin;
    d.keepTriangles = topCap_.triangles.begin;
  } else {
    d.keepVertices = mesh_.vertices.size();
    d.keepStrips = mesh_.strips.size();
    d.keepFans = mesh_.fans.size();
    d.keepTriangles = mesh_.triangles.size();
  }
}

void SurfaceBuilder::appendSliceVertices(SliceRecord& rec, MeshDelta& d) {
  rec.firstVertex = static_cast<std::uint32_t>(d.keepVertices + d.vertices.size());
  for (const Vec2& p : rec.tess) d.vertices.push_back(toVec3f(Vec3{p.x, p.y, rec.zMm}));
}

void SurfaceBuilder::appendBand(std::size_t lower, MeshDelta& d) {
  SliceRecord& a = slices_[lower];
  SliceRecord& b = slices_[lower + 1];
  tileBand(a.tess, a.zMm, b.tess, b.zMm, options_.tile, scratch_, tiling_);
  const std::size_t before = d.strips.size(), fansBefore = d.fans.size();
  b.swapsBelow = appendBandStrip(tiling_, a.firstVertex, a.tess.size(), b.firstVertex,
                                 b.tess.size(), d.strips, &d.fans);
  b.bandBelow = rangeFrom(d.keepStrips, before, d.strips.size());
  b.bandBelowFans = rangeFrom(d.keepFans, fansBefore, d.fans.size());
}

double SurfaceBuilder::capHeight(std::size_t slice, bool top) const {
  double h = options_.singleSliceCapMm;
  if (slices_.size() > 1) {
    const std::size_t other = top ? slice - 1 : slice + 1;
    h = options_.capHeightFraction * std::abs(slices_[slice].zMm - slices_[other].zMm);
  }
  return top ? h : -h;
}

SurfaceBuilder::CapRecord SurfaceBuilder::appendCapFor(std::size_t slice, bool top,
                                                       MeshDelta& d) {
  const SliceRecord& rec = slices_[slice];
  const std::size_t v0 = d.vertices.size(), s0 = d.strips.size(), f0 = d.fans.size(),
                    t0 = d.triangles.size();
  CapOutput out{static_cast<std::uint32_t>(d.keepVertices + v0), &d.vertices, &d.strips, &d.fans,
                &d.triangles};
  Vec2 drift{};
  if (slices_.size() > 1) {  // centroid motion per mm, from the neighbour towards this end
    const SliceRecord& other = slices_[top ? slice - 1 : slice + 1];
    drift = (areaCentroid(rec.tess) - areaCentroid(other.tess)) *
            (1.0 / std::abs(rec.zMm - other.zMm));
  }
  appendCap(rec.tess, rec.zMm, capHeight(slice, top), drift, rec.firstVertex, options_.cap, out);
  d.capsAdded.push_back(CapRef{slice, 0, top});
  return CapRecord{rangeFrom(d.keepVertices, v0, d.vertices.size()),
                   rangeFrom(d.keepStrips, s0, d.strips.size()),
                   rangeFrom(d.keepFans, f0, d.fans.size()),
                   rangeFrom(d.keepTriangles, t0, d.triangles.size())};
}

Expected<MeshDelta> SurfaceBuilder::addSlice(const SliceContours& slice) {
  const std::size_t index = slices_.size();
  if (index > 0 && !(slice.zMm > slices_.back().zMm)) {
    return fail(ErrorCode::BadInput,
                "slice " + std::to_string(index) + " (z = " + std::to_string(slice.zMm) +
                    " mm) is not above slice " + std::to_string(index - 1) + " (z = " +
                    std::to_string(slices_.back().zMm) + " mm)");
  }
  SliceRecord rec;
  if (auto ok = prepare(slice, index, rec); !ok) return std::unexpected(ok.error());
  MeshDelta d;
  if (index <= 1) {
    // One or two slices: rebuild everything (the bottom cap's height needs the spacing).
    if (index == 1) {
      d.capsRemoved.push_back(CapRef{0, 0, false});
      d.capsRemoved.push_back(CapRef{0, 0, true});
    }
    slices_.push_back(std::move(rec));
    appendSliceVertices(slices_[0], d);
    bottomCap_ = appendCapFor(0, false, d);
    if (index == 1) {
      appendSliceVertices(slices_[1], d);
      appendBand(0, d);
    }
    topCap_ = appendCapFor(index, true, d);
  } else {
    beginDelta(d, true);
    d.capsRemoved.push_back(CapRef{index - 1, 0, true});
    slices_.push_back(std::move(rec));
    appendSliceVertices(slices_[index], d);
    appendBand(index - 1, d);
    topCap_ = appendCapFor(index, true, d);
  }
  applyDelta(mesh_, d);
  return d;
}

Expected<MeshDelta> SurfaceBuilder::replaceSlice(std::size_t index, const SliceContours& slice) {
  const std::size_t count = slices_.size();
  if (index >= count) {
    return fail(ErrorCode::BadInput, "replaceSlice: slice " + std::to_string(index) +
                                         " does not exist (" + std::to_string(count) + " slices)");
  }
  if ((index > 0 && !(slice.zMm > slices_[index - 1].zMm)) ||
      (index + 1 < count && !(slice.zMm < slices_[index + 1].zMm))) {
    return fail(ErrorCode::BadInput, "replaceSlice: slice " + std::to_string(index) +
                                         " must stay strictly between its neighbours in z");
  }
  SliceRecord rec;
  if (auto ok = prepare(slice, index, rec); !ok) return std::unexpected(ok.error());
  MeshDelta d;
  const std::size_t last = count - 1;
  d.capsRemoved.push_back(CapRef{last, 0, true});
  if (count <= 2) {
    d.capsRemoved.push_back(CapRef{0, 0, false});
    slices_[index] = std::move(rec);
    appendSliceVertices(slices_[0], d);
    bottomCap_ = appendCapFor(0, false, d);
    if (count == 2) {
      appendSliceVertices(slices_[1], d);
      appendBand(0, d);
    }
    topCap_ = appendCapFor(last, true, d);
    applyDelta(mesh_, d);
    return d;
  }
  beginDelta(d, true);
  if (index > 0) {
    d.clearedStrips.push_back(slices_[index].bandBelow);
    d.clearedFans.push_back(slices_[index].bandBelowFans);
  }
  if (index < last) {
    d.clearedStrips.push_back(slices_[index + 1].bandBelow);
    d.clearedFans.push_back(slices_[index + 1].bandBelowFans);
  }
  const bool newBottom = index <= 1;
  if (newBottom) {
    d.capsRemoved.push_back(CapRef{0, 0, false});
    d.clearedStrips.push_back(bottomCap_.strips);
    d.clearedFans.push_back(bottomCap_.fans);
    d.clearedTriangles.push_back(bottomCap_.triangles);
  }
  rec.bandBelow = slices_[index].bandBelow;
  rec.bandBelowFans = slices_[index].bandBelowFans;
  slices_[index] = std::move(rec);
  appendSliceVertices(slices_[index], d);
  if (index > 0) appendBand(index - 1, d);
  if (index < last) appendBand(index, d);
  if (newBottom) bottomCap_ = appendCapFor(0, false, d);
  topCap_ = appendCapFor(last, true, d);
  applyDelta(mesh_, d);
  return d;
}

Expected<StripMesh> reconstruct(const ContourStack& stack, const SurfaceOptions& options) {
  SurfaceOptions o = options;
  o.expectedSlices = stack.slices.size();
  SurfaceBuilder builder(o);
  for (const SliceContours& s : stack.slices) {
    if (auto d = builder.addSlice(s); !d) return std::unexpected(d.error());
  }
  return builder.mesh();
}

}  // namespace contessa::recon
