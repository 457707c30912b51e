#include "recon/contour_stack_io.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "recon/contour_ops.hpp"

namespace contessa::recon {
namespace {

using Json = nlohmann::json;

std::string numberText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::unexpected<Error> bad(std::string_view src, const std::string& what) {
  return fail(ErrorCode::BadInput, std::string(src) + ": " + what);
}

Expected<ContourStack> fromJson(const Json& doc, std::string_view src,
                                std::vector<std::string>* warnings) {
  if (!doc.is_object()) return bad(src, "top level is not a JSON object");
  const auto fmt = doc.find("format");
  if (fmt == doc.end() || !fmt->is_string() || fmt->get<std::string>() != "contessa-contours") {
    return bad(src, "\"format\" must be \"contessa-contours\"");
  }
  const auto ver = doc.find("version");
  if (ver == doc.end() || !ver->is_number_integer() || ver->get<long long>() != 1) {
    return bad(src, "\"version\" must be 1 (this reader knows version 1)");
  }
  const auto units = doc.find("units");
  if (units == doc.end() || !units->is_string() || units->get<std::string>() != "mm") {
    return bad(src, "\"units\" must be \"mm\"");
  }
  const auto slices = doc.find("slices");
  if (slices == doc.end() || !slices->is_array()) {
    return bad(src, "\"slices\" must be an array");
  }
  ContourStack stack;
  stack.slices.reserve(slices->size());
  for (std::size_t s = 0; s < slices->size(); ++s) {
    const Json& js = (*slices)[s];
    const std::string where = "slice " + std::to_string(s);
    if (!js.is_object()) return bad(src, where + " is not an object");
    const auto z = js.find("z");
    if (z == js.end() || !z->is_number()) {
      return bad(src, where + ": \"z\" must be a number");
    }
    const auto contours = js.find("contours");
    if (contours == js.end() || !contours->is_array()) {
      return bad(src, where + ": \"contours\" must be an array");
    }
    SliceContours slice;
    slice.zMm = z->get<double>();
    slice.contours.reserve(contours->size());
    for (std::size_t c = 0; c < contours->size(); ++c) {
      const Json& jc = (*contours)[c];
      const std::string cw = where + ", contour " + std::to_string(c);
      const auto pts = jc.is_object() ? jc.find("points") : jc.end();
      if (!jc.is_object() || pts == jc.end() || !pts->is_array()) {
        return bad(src, cw + ": needs \"points\": [[x,y],...]");
      }
      Polygon poly;
      poly.points.reserve(pts->size());
      for (std::size_t p = 0; p < pts->size(); ++p) {
        const Json& jp = (*pts)[p];
        if (!jp.is_array() || jp.size() != 2 || !jp[0].is_number() || !jp[1].is_number()) {
          return bad(src, cw + ", point " + std::to_string(p) + ": must be [x, y] (two numbers)");
        }
        poly.points.push_back(Vec2{jp[0].get<double>(), jp[1].get<double>()});
      }
      slice.contours.push_back(std::move(poly));
    }
    stack.slices.push_back(std::move(slice));
  }
  if (auto ok = validateContourStack(stack, src, warnings); !ok) return std::unexpected(ok.error());
  return stack;
}

}  // namespace

Expected<void> validateContourStack(ContourStack& stack, std::string_view src,
                                    std::vector<std::string>* warnings) {
  if (stack.slices.empty()) return bad(src, "the stack has no slices");
  for (std::size_t s = 0; s < stack.slices.size(); ++s) {
    SliceContours& slice = stack.slices[s];
    const std::string where = "slice " + std::to_string(s);
    if (!std::isfinite(slice.zMm) || std::abs(slice.zMm) > kMaxAbsCoordinateMm) {
      return bad(src, where + ": z = " + numberText(slice.zMm) + " is not a usable position in mm");
    }
    if (s > 0 && !(slice.zMm > stack.slices[s - 1].zMm)) {
      return bad(src, where + " (z = " + numberText(slice.zMm) + ") is not above slice " +
                          std::to_string(s - 1) + " (z = " + numberText(stack.slices[s - 1].zMm) +
                          "): slices must be sorted by strictly increasing z");
    }
    for (std::size_t c = 0; c < slice.contours.size(); ++c) {
      const std::string cw = std::string(src) + ": " + where + ", contour " + std::to_string(c);
      if (auto ok = checkContour(slice.contours[c].points, cw, warnings); !ok) return ok;
    }
  }
  return {};
}

Expected<ContourStack> parseContourStack(std::string_view json, std::string_view sourceName,
                                         std::vector<std::string>* warnings) {
  Json doc;
  try {
    doc = Json::parse(json.begin(), json.end());
  } catch (const Json::parse_error& e) {
    return fail(ErrorCode::BadInput, std::string(sourceName) + ": not valid JSON at byte " +
                                         std::to_string(e.byte) + " (" + e.what() + ")");
  } catch (const std::exception& e) {
    return fail(ErrorCode::BadInput, std::string(sourceName) + ": " + e.what());
  }
  try {
    return fromJson(doc, sourceName, warnings);
  } catch (
      const std::exception& e) {  // type errors cannot happen after the checks; belt and braces
    return fail(ErrorCode::BadInput, std::string(sourceName) + ": " + e.what());
  }
}

Expected<ContourStack> readContourStack(const std::filesystem::path& path,
                                        std::vector<std::string>* warnings) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return fail(ErrorCode::Io, path.string() + ": cannot read (" + ec.message() + ")");
  if (size > (1ULL << 30)) {
    return fail(ErrorCode::BadInput, path.string() + ": larger than 1 GiB, not a contour stack");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::Io, path.string() + ": cannot open for reading");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    return fail(ErrorCode::Io, path.string() + ": short read");
  }
  return parseContourStack(text, path.string(), warnings);
}

std::string contourStackToJson(const ContourStack& stack) {
  std::string out =
      "{\"format\":\"contessa-contours\",\"version\":1,\"units\":\"mm\",\"slices\":[\n";
  for (std::size_t s = 0; s < stack.slices.size(); ++s) {
    const SliceContours& slice = stack.slices[s];
    out += " {\"z\":" + numberText(slice.zMm) + ",\"contours\":[";
    for (std::size_t c = 0; c < slice.contours.size(); ++c) {
      out += c == 0 ? "\n  {\"points\":[" : ",\n  {\"points\":[";
      const auto& pts = slice.contours[c].points;
      for (std::size_t p = 0; p < pts.size(); ++p) {
        if (p > 0) out += ',';
        out += '[' + numberText(pts[p].x) + ',' + numberText(pts[p].y) + ']';
      }
      out += "]}";
    }
    out += s + 1 < stack.slices.size() ? "]},\n" : "]}\n";
  }
  out += "]}\n";
  return out;
}

Expected<void> writeContourStack(const ContourStack& stack, const std::filesystem::path& path) {
  const std::string text = contourStackToJson(stack);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return fail(ErrorCode::Io, tmp.string() + ": cannot open for writing");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) return fail(ErrorCode::Io, tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    return fail(ErrorCode::Io, path.string() + ": cannot rename into place (" + ec.message() + ")");
  return {};
}

}  // namespace contessa::recon
