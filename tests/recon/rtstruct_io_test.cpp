#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "recon/contour_stack_io.hpp"
#include "recon/rtstruct_io.hpp"
#include "support/paths.hpp"

using namespace contessa;
using namespace contessa::recon;

namespace {

std::filesystem::path eclipseFile() {
  return test::sharedDataDir() / "slicerrt-eclipse-prostate" / "RS.EclipseProstatePhantom.dcm";
}
std::filesystem::path dicompylerFile() {
  return test::sharedDataDir() / "dicompyler-rtss" / "rtss.dcm";
}

std::string bytesOf(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  REQUIRE(out);
}

/// Where the value of the first element with `tag` (group, element) starts and how long it is,
/// in an implicit-VR little-endian file (both data files are: tag, 4-byte length, value).
struct ValueSpan {
  std::size_t offset = 0;
  std::size_t length = 0;
};
ValueSpan firstValue(const std::string& bytes, std::uint16_t group, std::uint16_t element) {
  const char tag[4] = {char(group & 0xFF), char(group >> 8), char(element & 0xFF),
                       char(element >> 8)};
  const std::size_t at = bytes.find(std::string_view(tag, 4));
  REQUIRE(at != std::string::npos);
  std::size_t length = 0;
  for (int i = 3; i >= 0; --i)
    length = length * 256 + static_cast<unsigned char>(bytes[at + 4 + static_cast<std::size_t>(i)]);
  REQUIRE(at + 8 + length <= bytes.size());
  return {at + 8, length};
}

/// The error of reading `roi` from a patched copy of the Eclipse file.
std::string errorOfPatched(const std::string& bytes, const char* roi) {
  const auto path = test::scratchDir("rtstruct_patch") / "RS.patched.dcm";
  writeBytes(path, bytes);
  std::vector<std::string> warnings;
  auto r = readRtStructRoi(path, roi, &warnings);
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().code == ErrorCode::BadInput);
  CHECK(r.error().message.rfind(path.string() + ": ", 0) == 0);
  return r.error().message;
}

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_SUITE("recon") {
  TEST_CASE("the Eclipse prostate structure set lists its ROIs with their contour counts") {
    auto rois = listRtStructRois(eclipseFile());
    REQUIRE(rois.has_value());
    const auto find = [&](std::string_view name) {
      return std::find_if(rois->begin(), rois->end(),
                          [&](const RtRoi& r) { return r.name == name; });
    };
    for (const char* name :
         {"Bladder", "PTV", "Rectum", "BODY", "Femoral Head Lt", "Femoral Head RT"}) {
      CAPTURE(name);
      CHECK(find(name) != rois->end());
    }
    REQUIRE(find("Bladder") != rois->end());
    CHECK(find("Bladder")->contours == 21);
    CHECK(find("PTV")->contours == 20);
    CHECK(find("Rectum")->contours == 40);
    CHECK(find("CTV")->contours == 0);  // listed in the structure set, never contoured
  }

  TEST_CASE("the Eclipse bladder reads as 21 single-contour slices 2.5 mm apart") {
    std::vector<std::string> warnings;
    auto stack = readRtStructRoi(eclipseFile(), "Bladder", &warnings);
    REQUIRE(stack.has_value());
    CHECK(warnings.empty());
    REQUIRE(stack->slices.size() == 21);
    for (std::size_t s = 0; s < stack->slices.size(); ++s) {
      CAPTURE(s);
      CHECK(stack->slices[s].contours.size() == 1);
      if (s > 0)
        CHECK(stack->slices[s].zMm - stack->slices[s - 1].zMm ==
              doctest::Approx(2.5).epsilon(1e-9));
    }
  }

  TEST_CASE("the Eclipse bladder matches the pydicom-made fixture point for point") {
    // The fixture rounds to 1e-4 mm (scripts/rtss_to_contours.py); 1e-3 mm covers that.
    std::vector<std::string> warnings;
    auto fixture =
        readContourStack(test::sourceDir() / "fixtures" / "eclipse_bladder.json", &warnings);
    REQUIRE(fixture.has_value());
    auto stack = readRtStructRoi(eclipseFile(), "Bladder", &warnings);
    REQUIRE(stack.has_value());
    REQUIRE(stack->slices.size() == fixture->slices.size());
    double worstMm = 0.0;
    for (std::size_t s = 0; s < stack->slices.size(); ++s) {
      const SliceContours& a = stack->slices[s];
      const SliceContours& b = fixture->slices[s];
      CAPTURE(s);
      CHECK(std::abs(a.zMm - b.zMm) <= 1e-3);
      REQUIRE(a.contours.size() == b.contours.size());
      for (std::size_t c = 0; c < a.contours.size(); ++c) {
        REQUIRE(a.contours[c].points.size() == b.contours[c].points.size());
        for (std::size_t p = 0; p < a.contours[c].points.size(); ++p) {
          const Vec2 d = a.contours[c].points[p] - b.contours[c].points[p];
          worstMm = std::max({worstMm, std::abs(d.x), std::abs(d.y)});
        }
      }
    }
    CHECK(worstMm <= 1e-3);
  }

  TEST_CASE("ROI names match regardless of case") {
    std::vector<std::string> warnings;
    auto lower = readRtStructRoi(eclipseFile(), "bladder", &warnings);
    auto exact = readRtStructRoi(eclipseFile(), "Bladder", &warnings);
    REQUIRE(lower.has_value());
    REQUIRE(exact.has_value());
    CHECK(*lower == *exact);
  }

  TEST_CASE("the dicompyler left lung reads as 165 contours on 80 planes") {
    auto rois = listRtStructRois(dicompylerFile());
    REQUIRE(rois.has_value());
    const auto lung = std::find_if(rois->begin(), rois->end(),
                                   [](const RtRoi& r) { return r.name == "Lt Lung"; });
    REQUIRE(lung != rois->end());
    CHECK(lung->contours == 165);
    CHECK(std::find_if(rois->begin(), rois->end(),
                       [](const RtRoi& r) { return r.name == "Heart"; }) != rois->end());

    std::vector<std::string> warnings;
    auto stack = readRtStructRoi(dicompylerFile(), "Lt Lung", &warnings);
    REQUIRE(stack.has_value());
    CHECK(warnings.empty());
    std::size_t total = 0, several = 0;
    for (const SliceContours& slice : stack->slices) {
      total += slice.contours.size();
      several += slice.contours.size() > 1 ? 1 : 0;
    }
    CHECK(stack->slices.size() == 80);
    CHECK(total == 165);
    CHECK(several == 40);
    for (std::size_t s = 1; s < stack->slices.size(); ++s)
      CHECK(stack->slices[s].zMm > stack->slices[s - 1].zMm + 1e-3);
  }

  TEST_CASE("files that cannot be read or are not RT structure sets are refused") {
    SUBCASE("a missing file is an I/O error") {
      const auto path = test::scratchDir("rtstruct_missing") / "absent.dcm";
      auto r = listRtStructRois(path);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::Io);
      CHECK(contains(r.error().message, path.string()));
      auto s = readRtStructRoi(path, "Bladder", nullptr);
      REQUIRE_FALSE(s.has_value());
      CHECK(s.error().code == ErrorCode::Io);
    }
    SUBCASE("a text file named .dcm is bad input") {
      const auto path = test::scratchDir("rtstruct_text") / "notes.dcm";
      writeBytes(path, "This is not a DICOM file, only some text.\n");
      auto r = listRtStructRois(path);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::BadInput);
      CHECK(r.error().message.rfind(path.string() + ": ", 0) == 0);
    }
    SUBCASE("a CT image is not an RT structure set") {
      const auto path = test::sharedDataDir() / "dicompyler-rtss" / "ct.0.dcm";
      auto r = readRtStructRoi(path, "Lt Lung", nullptr);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::BadInput);
      CHECK(contains(r.error().message, "not an RT structure set"));
      CHECK(contains(r.error().message, "'CT'"));
    }
    SUBCASE("an unknown ROI name lists the available names") {
      auto r = readRtStructRoi(eclipseFile(), "Prostate", nullptr);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == ErrorCode::BadInput);
      CHECK(contains(r.error().message, "no ROI named 'Prostate'"));
      CHECK(contains(r.error().message, "'Bladder'"));
      CHECK(contains(r.error().message, "'Rectum'"));
      CHECK(contains(r.error().message, "'Femoral Head Lt'"));
    }
    SUBCASE("an ROI without closed contours is bad input") {
      auto r = readRtStructRoi(eclipseFile(), "CTV", nullptr);
      REQUIRE_FALSE(r.has_value());
      CHECK(contains(r.error().message, "no CLOSED_PLANAR contour"));
    }
  }

  TEST_CASE("malformed contour items are refused naming the item") {
    // The Eclipse file's first contour item is BODY's (ROIContourSequence item 0), 602 points at
    // z = -122.5 starting "104.003725\-69.8548285625\-122.5\...".
    const std::string original = bytesOf(eclipseFile());
    const ValueSpan data = firstValue(original, 0x3006, 0x0050);   // ContourData
    const ValueSpan count = firstValue(original, 0x3006, 0x0046);  // NumberOfContourPoints
    const std::string_view value(original.data() + data.offset, data.length);
    REQUIRE(value.substr(0, 33) == "104.003725\\-69.8548285625\\-122.5\\");
    REQUIRE(std::string_view(original.data() + count.offset, count.length) == "602 ");
    const std::string item = "ROIContourSequence item 0, ContourSequence item 0";

    SUBCASE("a non-numeric value") {
      std::string bytes = original;
      bytes[data.offset] = 'x';
      const std::string e = errorOfPatched(bytes, "BODY");
      CHECK(contains(e, item));
      CHECK(contains(e, "Contour Data value 0 ('x04.003725') is not a finite number"));
    }
    SUBCASE("a value count that is not a multiple of 3") {
      std::string bytes = original;
      const std::size_t lastSep = value.rfind('\\');
      std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(data.offset + lastSep),
                bytes.begin() + static_cast<std::ptrdiff_t>(data.offset + data.length), ' ');
      const std::string e = errorOfPatched(bytes, "BODY");
      CHECK(contains(e, item));
      CHECK(contains(e, "1805 values, not a multiple of 3"));
    }
    SUBCASE("a point count that disagrees with the data") {
      std::string bytes = original;
      bytes[count.offset + 2] = '3';
      const std::string e = errorOfPatched(bytes, "BODY");
      CHECK(contains(e, item));
      CHECK(contains(e, "Number of Contour Points is 603 but Contour Data holds 602 points"));
    }
    SUBCASE("a point off the contour's plane") {
      std::string bytes = original;
      bytes[data.offset + 33 + value.substr(33).find("-122.5") + 3] = '3';  // point 1: z = -123.5
      const std::string e = errorOfPatched(bytes, "BODY");
      CHECK(contains(e, item));
      CHECK(contains(e, "point 1 has z = -123.5"));
      CHECK(contains(e, "not axial"));
    }
    SUBCASE("a contour that crosses itself, found by validation") {
      std::string bytes = original;
      const std::size_t y1 = 33 + value.substr(33).find('\\') + 1;  // point 1's y, 14 characters
      REQUIRE(value.substr(y1, 14) == "-69.8548285625");
      std::copy_n("+300.000000000", 14,
                  bytes.begin() + static_cast<std::ptrdiff_t>(data.offset + y1));
      const std::string e = errorOfPatched(bytes, "BODY");
      CHECK(contains(e, "slice 0, contour 0: contour crosses itself"));
      CHECK(contains(e, "[" + item + ", z = -122.5 mm]"));
    }
  }

  TEST_CASE("truncated structure sets give an error or a valid stack, never a crash") {
    const std::string original = bytesOf(eclipseFile());
    const auto dir = test::scratchDir("rtstruct_truncated");
    const std::size_t n = original.size();
    std::size_t refused = 0;
    for (const std::size_t size :
         {std::size_t{0}, std::size_t{1}, std::size_t{128}, std::size_t{132}, std::size_t{200},
          std::size_t{400}, std::size_t{1000}, std::size_t{5000}, std::size_t{12590}, n / 7, n / 3,
          n / 2, 2 * n / 3, n - 1000, n - 10, n - 1}) {
      CAPTURE(size);
      const auto path = dir / ("RS.cut" + std::to_string(size) + ".dcm");
      writeBytes(path, std::string_view(original).substr(0, size));
      auto rois = listRtStructRois(path);
      std::vector<std::string> warnings;
      auto stack = readRtStructRoi(path, "Bladder", &warnings);
      if (!rois) CHECK(rois.error().code == ErrorCode::BadInput);
      if (stack) {
        ContourStack copy = *stack;  // what came back must pass validation again unchanged
        CHECK(validateContourStack(copy, "again", nullptr).has_value());
        CHECK(copy == *stack);
      } else {
        CHECK(stack.error().code == ErrorCode::BadInput);
        ++refused;
      }
    }
    CHECK(refused > 0);
  }
}
