// Reads a DICOM RT Structure Set (RTSTRUCT) with DCMTK's dcmdata: the Structure Set module's
// StructureSetROISequence (3006,0020) — ROI Number (3006,0022) → ROI Name (3006,0026) — and
// the ROI Contour module's ROIContourSequence (3006,0039): per ROI (Referenced ROI Number
// (3006,0084)) a ContourSequence (3006,0040) of items with Contour Geometric Type (3006,0042),
// Number of Contour Points (3006,0046) and Contour Data (3006,0050, DS x\y\z triplets in
// patient mm). DICOM PS3.3 C.8.8.5 (Structure Set Module) and C.8.8.6 (ROI Contour Module).
//
// The file is untrusted: every attribute is looked up with DCMTK's findAndGet* (which return a
// condition, never crash on absent or mistyped elements), ContourData is parsed here with
// std::from_chars so that a non-numeric value is an error rather than DCMTK's silent 0, and a
// truncated file is either refused by DCMTK's parser or yields items that the checks below and
// validateContourStack accept or reject like any other.
#include "recon/rtstruct_io.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <system_error>

// DCMTK's headers are found under /usr/include, a system directory: their warnings stay quiet.
#include <dcmtk/config/osconfig.h>  // must precede every other DCMTK header
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcdict.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcsequen.h>

#include "recon/contour_stack_io.hpp"

namespace contessa::recon {
namespace {

/// Contours of one ROI whose z differ by at most this much form one slice; it is also how far
/// a point may leave its contour's plane (DICOM writers print 0.01 mm or finer, so real planes
/// are far more than 1e-3 mm apart).
constexpr double kPlaneToleranceMm = 1e-3;
constexpr std::uintmax_t kMaxFileBytes = 1ULL << 30;

std::unexpected<Error> bad(const std::string& src, const std::string& what) {
  return fail(ErrorCode::BadInput, src + ": " + what);
}

std::string trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(first, last - first + 1));
}

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
           return lower(x) == lower(y);
         });
}

/// A value from the file as it may appear in a message: at most 32 characters, bytes outside
/// printable ASCII shown as '?'.
std::string quotable(std::string_view s) {
  std::string out;
  for (const char c : s.substr(0, 32)) out += c >= ' ' && c <= '~' ? c : '?';
  return s.size() > 32 ? out + "..." : out;
}

std::string numberText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// A loaded RTSTRUCT: the DCMTK file object (owner) and its two top-level sequences, which
/// point into it and live as long as `file`.
struct RtStructFile {
  std::unique_ptr<DcmFileFormat> file;
  DcmSequenceOfItems* rois = nullptr;         // StructureSetROISequence
  DcmSequenceOfItems* roiContours = nullptr;  // ROIContourSequence
};

Expected<RtStructFile> openRtStruct(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return fail(ErrorCode::Io, src + ": cannot read (is a directory)");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return fail(ErrorCode::Io, src + ": cannot read (" + ec.message() + ")");
  if (size > kMaxFileBytes) return bad(src, "larger than 1 GiB, not an RT structure set");
  if (!std::ifstream(path, std::ios::binary)) {
    return fail(ErrorCode::Io, src + ": cannot open for reading");
  }
  // The attribute names and VRs of implicit-VR files come from DCMTK's data dictionary
  // (Debian installs it as a file, found through DCMDICTPATH or the compiled-in default).
  if (!dcmDataDict.isDictionaryLoaded()) {
    return fail(ErrorCode::Unsupported,
                src + ": DCMTK has no DICOM data dictionary loaded (check DCMDICTPATH)");
  }

  RtStructFile rt;
  rt.file = std::make_unique<DcmFileFormat>();
  // Load every value now (no lazy loading): the file is closed when loadFile returns and a
  // truncated value is reported here, not by a later getter.
  const OFCondition loaded = rt.file->loadFile(OFFilename(src.c_str()), EXS_Unknown, EGL_noChange,
                                               std::numeric_limits<Uint32>::max(), ERM_autoDetect);
  if (loaded.bad()) {
    return bad(src, std::string("not a readable DICOM file (DCMTK: ") + loaded.text() + ")");
  }
  DcmDataset* ds = rt.file->getDataset();
  if (ds == nullptr) return bad(src, "not a readable DICOM file (no data set)");
  OFString modality;
  if (ds->findAndGetOFString(DCM_Modality, modality).bad()) {
    return bad(src, "not an RT structure set (no Modality (0008,0060); is it DICOM?)");
  }
  if (trimmed(modality.c_str()) != "RTSTRUCT") {
    return bad(src, "not an RT structure set (Modality is '" + trimmed(modality.c_str()) +
                        "', expected RTSTRUCT)");
  }
  if (ds->findAndGetSequence(DCM_StructureSetROISequence, rt.rois).bad() || rt.rois == nullptr) {
    return bad(src, "RTSTRUCT without StructureSetROISequence (3006,0020)");
  }
  if (ds->findAndGetSequence(DCM_ROIContourSequence, rt.roiContours).bad() ||
      rt.roiContours == nullptr) {
    return bad(src, "RTSTRUCT without ROIContourSequence (3006,0039)");
  }
  return rt;
}

Expected<std::vector<RtRoi>> roisOf(const RtStructFile& rt, const std::string& src) {
  std::vector<RtRoi> rois;
  for (unsigned long i = 0; i < rt.rois->card(); ++i) {
    DcmItem* item = rt.rois->getItem(i);
    const std::string where = "StructureSetROISequence item " + std::to_string(i);
    Sint32 number = 0;
    if (item == nullptr || item->findAndGetSint32(DCM_ROINumber, number).bad()) {
      return bad(src, where + ": no numeric ROI Number (3006,0022)");
    }
    OFString name;
    if (item->findAndGetOFString(DCM_ROIName, name).bad()) name.clear();  // Type 2: may be empty
    rois.push_back(RtRoi{static_cast<int>(number), trimmed(name.c_str()), 0});
  }
  return rois;
}

/// The ReferencedROINumber of ROIContourSequence item `i`.
Expected<int> referencedRoi(DcmItem* item, const std::string& src, unsigned long i) {
  Sint32 number = 0;
  if (item == nullptr || item->findAndGetSint32(DCM_ReferencedROINumber, number).bad()) {
    return bad(src, "ROIContourSequence item " + std::to_string(i) +
                        ": no numeric Referenced ROI Number (3006,0084)");
  }
  return static_cast<int>(number);
}

/// The geometric type of a ContourSequence item, trimmed ("" when absent: the caller decides).
std::string geometricType(DcmItem* contour) {
  OFString type;
  if (contour == nullptr || contour->findAndGetOFString(DCM_ContourGeometricType, type).bad()) {
    return {};
  }
  return trimmed(type.c_str());
}

/// Parses ContourData (DS values separated by backslashes) into x, y, z triplets. `where`
/// names the item for messages.
Expected<std::vector<Vec3>> contourPoints(DcmItem* contour, const std::string& src,
                                          const std::string& where) {
  OFString text;
  if (contour->findAndGetOFStringArray(DCM_ContourData, text).bad()) {
    return bad(src, where + ": no Contour Data (3006,0050)");
  }
  std::vector<double> values;
  const std::string_view all(text.c_str(), text.length());
  std::size_t start = 0;
  while (start <= all.size() && !all.empty()) {
    const std::size_t end = std::min(all.find('\\', start), all.size());
    std::string_view token = all.substr(start, end - start);
    while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
    while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);  // DS allows a '+'
    double v = 0.0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (token.empty() || r.ec != std::errc() || r.ptr != token.data() + token.size() ||
        !std::isfinite(v)) {
      return bad(src, where + ": Contour Data value " + std::to_string(values.size()) + " ('" +
                          quotable(trimmed(all.substr(start, end - start))) +
                          "') is not a finite number");
    }
    values.push_back(v);
    start = end + 1;
  }
  if (values.empty()) return bad(src, where + ": Contour Data is empty");
  if (values.size() % 3 != 0) {
    return bad(src, where + ": Contour Data has " + std::to_string(values.size()) +
                        " values, not a multiple of 3 (x\\y\\z triplets)");
  }
  Sint32 declared = 0;
  if (contour->findAndGetSint32(DCM_NumberOfContourPoints, declared).good() &&
      static_cast<std::size_t>(std::max<Sint32>(declared, 0)) * 3 != values.size()) {
    return bad(src, where + ": Number of Contour Points is " + std::to_string(declared) +
                        " but Contour Data holds " + std::to_string(values.size() / 3) + " points");
  }
  std::vector<Vec3> points(values.size() / 3);
  for (std::size_t p = 0; p < points.size(); ++p) {
    points[p] = Vec3{values[3 * p], values[3 * p + 1], values[3 * p + 2]};
  }
  return points;
}

/// One CLOSED_PLANAR contour on its way into a slice; `order` is its place in the file.
struct PlanarContour {
  double zMm = 0.0;
  std::size_t order = 0;
  std::string origin;  // "ROIContourSequence item i, ContourSequence item j"
  Polygon polygon;
};

/// Adds DICOM item indices to a validation message "src: slice S, contour C...", so that the
/// user can find the contour in the file; other messages come back unchanged.
Error withItemOrigin(Error error, const std::vector<std::vector<const PlanarContour*>>& slices) {
  const std::string key = ": slice ";
  const auto at = error.message.find(key);
  if (at == std::string::npos) return error;
  const char* p = error.message.c_str() + at + key.size();
  const char* end = error.message.c_str() + error.message.size();
  std::size_t s = 0, c = 0;
  auto r = std::from_chars(p, end, s);
  const std::string_view mid = ", contour ";
  if (r.ec != std::errc() ||
      std::string_view(r.ptr, static_cast<std::size_t>(end - r.ptr)).substr(0, mid.size()) != mid) {
    return error;
  }
  r = std::from_chars(r.ptr + mid.size(), end, c);
  if (r.ec != std::errc() || s >= slices.size() || c >= slices[s].size()) return error;
  error.message += " [" + slices[s][c]->origin + ", z = " + numberText(slices[s][c]->zMm) + " mm]";
  return error;
}

Expected<ContourStack> readRoi(const RtStructFile& rt, const std::string& src,
                               std::string_view wanted, std::vector<std::string>* warnings) {
  auto rois = roisOf(rt, src);
  if (!rois) return std::unexpected(rois.error());
  const std::string want = trimmed(wanted);
  const RtRoi* roi = nullptr;
  std::size_t exact = 0, loose = 0;
  for (const RtRoi& r : *rois) exact += r.name == want ? 1 : 0;
  for (const RtRoi& r : *rois) {
    if (exact > 0 ? r.name == want : equalsIgnoringCase(r.name, want)) {
      ++loose;
      if (roi == nullptr) roi = &r;
    }
  }
  if (roi == nullptr || loose > 1) {
    std::string names;
    for (const RtRoi& r : *rois) names += (names.empty() ? "'" : ", '") + r.name + "'";
    return bad(src, std::string(loose > 1 ? "several ROIs are named '" : "no ROI named '") + want +
                        "'; the ROIs are: " + (names.empty() ? "(none)" : names));
  }
  const std::string roiText =
      "ROI '" + roi->name + "' (number " + std::to_string(roi->number) + ")";

  std::vector<PlanarContour> contours;
  std::map<std::string, std::size_t> skipped;  // geometric type → count
  for (unsigned long i = 0; i < rt.roiContours->card(); ++i) {
    DcmItem* item = rt.roiContours->getItem(i);
    auto ref = referencedRoi(item, src, i);
    if (!ref) return std::unexpected(ref.error());
    if (*ref != roi->number) continue;
    DcmSequenceOfItems* seq = nullptr;
    if (item->findAndGetSequence(DCM_ContourSequence, seq).bad() || seq == nullptr) continue;
    for (unsigned long j = 0; j < seq->card(); ++j) {
      DcmItem* contour = seq->getItem(j);
      const std::string origin = "ROIContourSequence item " + std::to_string(i) +
                                 ", ContourSequence item " + std::to_string(j);
      const std::string type = geometricType(contour);
      if (type.empty()) {
        return bad(src, roiText + ", " + origin + ": no Contour Geometric Type (3006,0042)");
      }
      if (type != "CLOSED_PLANAR") {
        ++skipped[type];
        continue;
      }
      auto points = contourPoints(contour, src, roiText + ", " + origin);
      if (!points) return std::unexpected(points.error());
      PlanarContour pc{(*points)[0].z, contours.size(), origin, {}};
      pc.polygon.points.reserve(points->size());
      for (std::size_t p = 0; p < points->size(); ++p) {
        const Vec3 q = (*points)[p];
        if (std::abs(q.z - pc.zMm) > kPlaneToleranceMm) {
          return bad(src, roiText + ", " + origin + ": point " + std::to_string(p) + " has z = " +
                              numberText(q.z) + " mm but point 0 has z = " + numberText(pc.zMm) +
                              " mm: the contour is not axial (all points must share one z)");
        }
        pc.polygon.points.push_back(Vec2{q.x, q.y});
      }
      contours.push_back(std::move(pc));
    }
  }
  if (warnings != nullptr) {
    for (const auto& [type, count] : skipped) {
      warnings->push_back(src + ": " + roiText + ": skipped " + std::to_string(count) + " " + type +
                          " contour(s) (only CLOSED_PLANAR contours form the stack)");
    }
  }
  if (contours.empty()) return bad(src, roiText + " has no CLOSED_PLANAR contour");

  // Group by plane: sort by z (file order among equal z), start a new slice whenever a contour
  // lies more than the tolerance above the slice's first contour; then restore file order
  // within each slice.
  std::vector<const PlanarContour*> byZ;
  byZ.reserve(contours.size());
  for (const PlanarContour& pc : contours) byZ.push_back(&pc);
  std::stable_sort(byZ.begin(), byZ.end(),
                   [](const PlanarContour* a, const PlanarContour* b) { return a->zMm < b->zMm; });
  std::vector<std::vector<const PlanarContour*>> slices;
  for (const PlanarContour* pc : byZ) {
    if (slices.empty() || pc->zMm - slices.back().front()->zMm > kPlaneToleranceMm) {
      slices.emplace_back();
    }
    slices.back().push_back(pc);
  }
  ContourStack stack;
  stack.slices.reserve(slices.size());
  for (auto& members : slices) {
    std::sort(members.begin(), members.end(),
              [](const PlanarContour* a, const PlanarContour* b) { return a->order < b->order; });
    SliceContours slice;
    slice.zMm = members.front()->zMm;
    for (const PlanarContour* pc : members) slice.contours.push_back(pc->polygon);
    stack.slices.push_back(std::move(slice));
  }
  if (auto ok = validateContourStack(stack, src, warnings); !ok) {
    return std::unexpected(withItemOrigin(ok.error(), slices));
  }
  return stack;
}

}  // namespace

Expected<std::vector<RtRoi>> listRtStructRois(const std::filesystem::path& path) {
  const std::string src = path.string();
  try {
    auto rt = openRtStruct(path);
    if (!rt) return std::unexpected(rt.error());
    auto rois = roisOf(*rt, src);
    if (!rois) return rois;
    for (unsigned long i = 0; i < rt->roiContours->card(); ++i) {
      DcmItem* item = rt->roiContours->getItem(i);
      auto ref = referencedRoi(item, src, i);
      if (!ref) return std::unexpected(ref.error());
      const auto roi = std::find_if(rois->begin(), rois->end(),
                                    [&](const RtRoi& r) { return r.number == *ref; });
      DcmSequenceOfItems* seq = nullptr;
      if (roi == rois->end() || item->findAndGetSequence(DCM_ContourSequence, seq).bad() ||
          seq == nullptr) {
        continue;
      }
      for (unsigned long j = 0; j < seq->card(); ++j) {
        if (geometricType(seq->getItem(j)) == "CLOSED_PLANAR") ++roi->contours;
      }
    }
    return rois;
  } catch (const std::exception& e) {
    // Only allocation failure (absurd lengths) can get here: DCMTK reports errors by condition.
    return bad(src, std::string("cannot be read as DICOM (") + e.what() + ")");
  }
}

Expected<ContourStack> readRtStructRoi(const std::filesystem::path& path, std::string_view roiName,
                                       std::vector<std::string>* warnings) {
  const std::string src = path.string();
  try {
    auto rt = openRtStruct(path);
    if (!rt) return std::unexpected(rt.error());
    return readRoi(*rt, src, roiName, warnings);
  } catch (const std::exception& e) {
    return bad(src, std::string("cannot be read as DICOM (") + e.what() + ")");
  }
}

}  // namespace contessa::recon
