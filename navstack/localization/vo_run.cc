#include "navstack/localization/vo_run.h"

#include <algorithm>

namespace navstack {

VoRun RunVisualOdometry(sensors::RgbdSource& source, VisualOdometry& vo) {
  VoRun run;
  for (std::optional<sensors::RgbdFrame> f = source.Next(); f; f = source.Next()) {
    if (run.results.empty()) vo.Reset(f->T_world_camera.value_or(Eigen::Isometry3d::Identity()));
    VoResult r = vo.Track(*f);
    if (r.status == VoStatus::kOk) run.estimate.push_back({f->timestamp, r.T_world_camera});
    if (f->T_world_camera) run.truth.push_back({f->timestamp, *f->T_world_camera});
    run.results.push_back(std::move(r));
  }
  return run;
}

VoSummary Summarize(const std::vector<VoResult>& results) {
  VoSummary s;
  for (const VoResult& r : results) {
    ++s.frames;
    (r.status == VoStatus::kOk ? s.ok : s.lost) += 1;
    if (r.stationary) ++s.stationary;
    if (r.restarted) ++s.restarted;
    s.mean_ms.features_ms += r.ms.features_ms;
    s.mean_ms.index_ms += r.ms.index_ms;
    s.mean_ms.track_ms += r.ms.track_ms;
    s.mean_ms.icp_ms += r.ms.icp_ms;
    s.mean_ms.update_ms += r.ms.update_ms;
    s.mean_ms.total_ms += r.ms.total_ms;
    s.max_total_ms = std::max(s.max_total_ms, r.ms.total_ms);
  }
  if (s.frames > 0) {
    const double n = static_cast<double>(s.frames);
    s.mean_ms.features_ms /= n;
    s.mean_ms.index_ms /= n;
    s.mean_ms.track_ms /= n;
    s.mean_ms.icp_ms /= n;
    s.mean_ms.update_ms /= n;
    s.mean_ms.total_ms /= n;
  }
  return s;
}

}  // namespace navstack
