// `--depth-scale` and `--intrinsics`, the two flags every command that reads a recorded log takes
// (vo, sensors info, sensors record, sensors compare): declared once, applied to SourceOptions once.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "scenarios/sensor_sources.h"
#include "sensors/tum_log.h"

namespace wfcli {

class LogFlags {
 public:
  // `log` names the log the flags apply to in the help ("a TUM log", "the --real TUM log").
  void Add(CLI::App& app, const std::string& log = "a TUM log") {
    depth_scale_opt_ = app.add_option("--depth-scale", depth_scale_,
                                      "depth units per metre of " + log +
                                          " (1000 for millimetres; default: the log's depth_scale.txt, else 5000)");
    app.add_option("--intrinsics", intrinsics_,
                   "FX,FY,CX,CY of " + log + " or fakenect dump (default: the log's intrinsics.txt)");
  }
  // Checks the flags that were given (wf::InputError naming the flag) and sets them on `so`.
  void Apply(scenarios::SourceSpecOptions& so) const {
    if (depth_scale_opt_ && depth_scale_opt_->count() > 0) {
      so.depth_units_per_m = sensors::CheckDepthUnitsPerM(depth_scale_, "--depth-scale");
    }
    if (!intrinsics_.empty()) so.intrinsics = scenarios::ParseIntrinsicsFlag(intrinsics_);
  }

 private:
  CLI::Option* depth_scale_opt_ = nullptr;
  double depth_scale_ = 0;
  std::string intrinsics_;
};

}  // namespace wfcli
