// trajectory.png and report.html of a run.
//
// trajectory.png: the plan image the stack parsed, with the parsed route (blue) and its numbered
// instant goals (orange), the obstacles (red), start and goal, and the walked path (green) with step
// numbers every few seconds, in the manner of the paper's figures 8 and 9, plus a legend; with a sensed
// localisation mode (not oracle) also the path the stack believed (magenta) beside the true one.
// report.html: self-contained (images as base64 data URIs, voice messages as <audio> data URIs), the
// metrics table, the event log and a plot of distance to route and heading error over time. Opens in
// a browser with no server.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "scenarios/espeak_speech.h"
#include "scenarios/metrics.h"

namespace scenarios {

struct ReportObstacle {
  std::vector<Eigen::Vector2d> outline_m;  // closed polygon, world
};

struct ReportSample {
  double t_s = 0;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double route_distance_m = 0;
  double cue_error_deg = 0;  // cue heading minus body heading
  Eigen::Vector2d estimate_m = Eigen::Vector2d::Zero();  // where the stack believed the walker was
  bool estimate_valid = false;
  double loc_error_m = 0;   // |estimate - truth|
  double confidence = 1;    // the localizer's (PoseEstimate::confidence)
  bool uncertain = false;   // guidance held the walker: the pose was not sure
};

struct ReportInput {
  cv::Mat plan_bgr;
  // World metres -> plan pixels (the inverse of the registration).
  double scale_m_per_px = 0.05;
  int image_height = 0;
  std::vector<Eigen::Vector2d> route_m;   // instant goals in order
  std::vector<std::string> goal_names;
  std::vector<ReportObstacle> obstacles;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero(), goal_m = Eigen::Vector2d::Zero();
  double goal_radius_m = 1.0;
  std::vector<ReportSample> samples;
  Metrics metrics;
  std::vector<SpokenMessage> messages;
  std::string events_log;
  std::string title;
};

cv::Mat DrawTrajectory(const ReportInput& in);
void WriteTrajectoryPng(const std::filesystem::path& path, const ReportInput& in);
// Writes report.html; reads `trajectory_png` and the WAVs to embed them.
void WriteReportHtml(const std::filesystem::path& path, const ReportInput& in,
                     const std::filesystem::path& trajectory_png);
std::string Base64(const std::string& bytes);

}  // namespace scenarios
