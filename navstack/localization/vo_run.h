// Running a VisualOdometry over a whole source: what `wayfinder vo`, the benchmark and the tests share.
#pragma once

#include <vector>

#include "navstack/localization/visual_odometry.h"
#include "sensors/rgbd_source.h"
#include "sensors/trajectory.h"

namespace navstack {

struct VoRun {
  std::vector<VoResult> results;   // one per frame read
  sensors::Trajectory estimate;    // the ok frames' poses at their timestamps
  sensors::Trajectory truth;       // the frames' own poses, where the source knows them
};

// Reads frames until the source ends (a source opened with a frame limit ends there). The odometry is reset at the first
// frame's own pose when it has one (so estimate and truth share a frame), else at identity.
VoRun RunVisualOdometry(sensors::RgbdSource& source, VisualOdometry& vo);

struct VoSummary {
  long frames = 0, ok = 0, lost = 0, stationary = 0;
  long restarted = 0;  // ok frames that restarted tracking after a loss (ours only)
  VoStageTimes mean_ms;  // per frame, over all frames
  double max_total_ms = 0;
};
VoSummary Summarize(const std::vector<VoResult>& results);

}  // namespace navstack
