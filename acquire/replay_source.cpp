// Replay of a sequence file (see replay_source.hpp).
#include "acquire/replay_source.hpp"

#include <cmath>

namespace contessa::acquire {

ReplaySource::ReplaySource(SequenceReader reader, ReplayOptions options,
                           std::vector<TimedPose> tracker)
    : reader_(std::move(reader)), options_(std::move(options)), tracker_(std::move(tracker)) {}

Expected<ReplaySource> ReplaySource::open(const std::string& path, const ReplayOptions& options) {
  if (!std::isfinite(options.sliceSpacingMm) || options.sliceSpacingMm < 0.0) {
    return fail(ErrorCode::BadInput, "slice spacing must be a positive number of mm");
  }
  auto reader = SequenceReader::open(path, SequenceReadOptions{options.transformName});
  if (!reader) return std::unexpected(reader.error());
  std::vector<TimedPose> tracker;
  if (!options.trackerPath.empty()) {
    std::size_t skipped = 0;
    auto poses = readTrackerPoses(options.trackerPath, options.transformName, &skipped);
    if (!poses) return std::unexpected(poses.error());
    if (poses->empty())
      return fail(ErrorCode::BadInput,
                  options.trackerPath + ": the tracker sequence has no valid pose");
    tracker = std::move(*poses);
  }
  ReplaySource s(std::move(*reader), options, std::move(tracker));
  return s;
}

Expected<bool> ReplaySource::next(Frame& out) {
  auto got = reader_.next(out);
  const auto& rw = reader_.warnings();
  for (; readerWarningsSeen_ < rw.size(); ++readerWarningsSeen_)
    warnings_.push_back(rw[readerWarningsSeen_]);
  if (!got || !*got) return got;
  const SequenceLayout& L = reader_.layout();
  const Mat4 pixels = Mat4::scale(L.spacingMm[0], L.spacingMm[1], 1.0);
  if (options_.sliceSpacingMm > 0.0) {
    out.pose =
        Mat4::translation(0.0, 0.0, static_cast<double>(out.index) * options_.sliceSpacingMm) *
        pixels;
    out.hasPose = true;
  } else if (!tracker_.empty()) {
    out.hasPose = false;
    if (!out.hasTimestamp) {
      warnings_.push_back(reader_.path() + ": frame " + std::to_string(out.index) +
                          " has no timestamp to join with the tracker: no pose");
    } else {
      const double t = static_cast<double>(out.timestampNs) * 1e-9;
      if (auto p = interpolatePose(tracker_, t, options_.trackerSlackS)) {
        out.pose = *p * pixels;
        out.hasPose = true;
      } else {
        warnings_.push_back(reader_.path() + ": frame " + std::to_string(out.index) + " at " +
                            std::to_string(t) +
                            " s lies outside the tracker's time range: no pose");
      }
    }
  }
  if (!out.hasPose && options_.trackerPath.empty()) {
    out.pose =
        Mat4::translation(0.0, 0.0, static_cast<double>(out.index) * L.spacingMm[2]) * pixels;
    out.hasPose = true;
    if (!warnedMetaIoPlacement_) {
      warnedMetaIoPlacement_ = true;
      warnings_.push_back(reader_.path() +
                          ": frames without a pose are placed as MetaIO places slices: parallel, " +
                          std::to_string(L.spacingMm[2]) +
                          " mm apart (ElementSpacing); give the slice spacing " +
                          "if that is wrong");
    }
  }
  return true;
}

std::uint64_t ReplaySource::frameCountHint() const { return reader_.layout().frames; }

std::string ReplaySource::describe() const {
  const SequenceLayout& L = reader_.layout();
  std::string d = "replay " + reader_.path() + " (" + std::to_string(L.frames) + " frames " +
                  std::to_string(L.width) + "x" + std::to_string(L.height) +
                  (L.isCompressed ? ", compressed" : "") + ")";
  if (!options_.trackerPath.empty()) d += " + tracker " + options_.trackerPath;
  return d;
}

const std::vector<std::string>& ReplaySource::warnings() const { return warnings_; }

}  // namespace contessa::acquire
