// contessa::acquire — poses between tracker samples: joining a video sequence with a separate
// tracker sequence by timestamp (FORMATS.md: translation linearly, rotation by slerp).
#pragma once

#include <optional>
#include <span>

#include "platform/mat4.hpp"

namespace contessa::acquire {

/// A timed pose of a tracker sequence.
struct TimedPose {
  double timestampS = 0.0;
  Mat4 pose;
};

/// The pose at time t between the two samples around it: translation linear, rotation by
/// quaternion slerp (rigid transforms assumed; scale, if any, interpolated linearly per axis).
/// Nothing when t lies outside the samples' time range by more than `slackS`, or there are
/// none; within the slack the nearest end is used. Reentrant.
[[nodiscard]] std::optional<Mat4> interpolatePose(std::span<const TimedPose> poses, double t,
                                                  double slackS = 0.0);

}  // namespace contessa::acquire
