// contessa::recon — reading a DICOM RT Structure Set (RTSTRUCT) as contour stacks,
// FORMATS.md "DICOM RT Structure Set (read)". No DCMTK type appears here: the reader links
// DCMTK privately.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.hpp"
#include "recon/geometry.hpp"

namespace contessa::recon {

/// One region of interest of an RT structure set.
struct RtRoi {
  int number = 0;            ///< ROI Number (3006,0022)
  std::string name;          ///< ROI Name (3006,0026), surrounding spaces removed
  std::size_t contours = 0;  ///< CLOSED_PLANAR contours of this ROI in ROIContourSequence
  friend bool operator==(const RtRoi&, const RtRoi&) = default;
};

/// Lists the ROIs of the RT structure set at `path`, in StructureSetROISequence order, each
/// with its number of CLOSED_PLANAR contours counted over ROIContourSequence (0 when the ROI
/// has no contour item). Errors: ErrorCode::Io when the file cannot be opened or read;
/// ErrorCode::BadInput, naming the file (and the sequence item at fault), when it is not DICOM,
/// not an RTSTRUCT (Modality is not RTSTRUCT, StructureSetROISequence or ROIContourSequence is
/// missing), or an item lacks a required attribute. Never crashes on truncated or corrupt
/// files. Reentrant (DCMTK's data dictionary is shared and locked by DCMTK).
[[nodiscard]] Expected<std::vector<RtRoi>> listRtStructRois(const std::filesystem::path& path);

/// Reads the CLOSED_PLANAR contours of the ROI named `roiName` (ASCII case-insensitive exact
/// match after trimming spaces; an exact-case match wins when several differ only in case) as
/// a contour stack in patient mm: x, y from ContourData; contours whose z agree within 1e-3 mm
/// form one slice (its z is that of the slice's first contour in the file; contours keep file
/// order), slices sorted by increasing z. Contours are assumed axial (the stack's z is the
/// patient z axis). POINT, OPEN_PLANAR and any other geometric type are skipped with one
/// warning per kind appended to `warnings` (when non-null). Keyhole contours (a hole joined to
/// its outer boundary by a thin in-and-out channel) are passed on as they come: they are single
/// contours, accepted when simple, rejected by validation when the channel's two sides touch.
/// The stack then goes through validateContourStack (contour_stack_io.hpp) with the file name as
/// source: repeated points (including a repeated first point) are dropped with a warning,
/// self-crossing or touching contours are rejected with slice, contour and edge in the message.
/// Errors: as listRtStructRois, plus BadInput when no ROI has that name (the message lists the
/// available names), the ROI has no CLOSED_PLANAR contour, or a contour item is malformed
/// (ContourData count not a multiple of 3 or disagreeing with NumberOfContourPoints,
/// non-numeric values, points not sharing one z): the message names the ROIContourSequence and
/// ContourSequence item indices (0-based). Reentrant.
[[nodiscard]] Expected<ContourStack> readRtStructRoi(const std::filesystem::path& path,
                                                     std::string_view roiName,
                                                     std::vector<std::string>* warnings);

}  // namespace contessa::recon
