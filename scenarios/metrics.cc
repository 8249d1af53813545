#include "scenarios/metrics.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"

namespace scenarios {

MeanStdMax Summarise(const std::vector<double>& v) {
  MeanStdMax r;
  if (v.empty()) return r;
  double sum = 0;
  for (double x : v) sum += x;
  r.mean = sum / v.size();
  double sq = 0;
  for (double x : v) sq += (x - r.mean) * (x - r.mean);
  r.std = std::sqrt(sq / v.size());
  r.max = *std::max_element(v.begin(), v.end());
  return r;
}

std::string MetricsToJson(const Metrics& m) {
  nlohmann::ordered_json j;
  j["scenario"] = m.scenario;
  j["outcome"] = m.outcome;
  j["success"] = m.success;
  j["passed"] = m.passed;
  j["completed"] = m.completed;
  j["failed_criteria"] = m.failed_criteria;
  nlohmann::ordered_json criteria = nlohmann::ordered_json::array();
  for (const Criterion& c : m.criteria) {
    criteria.push_back({{"name", c.name}, {"expected", c.expected}, {"actual", c.actual}, {"passed", c.passed}});
  }
  j["criteria"] = criteria;
  j["time_to_goal_s"] = m.time_to_goal_s < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(m.time_to_goal_s);
  j["sim_time_s"] = m.sim_time_s;
  j["path_length_m"] = m.path_length_m;
  j["optimal_length_m"] = m.optimal_length_m;
  j["spl"] = m.spl;
  j["obstacle_collisions"] = m.obstacle_collisions;
  j["scrapes"] = m.scrapes;
  j["scrapes_per_100m"] = m.scrapes_per_100m;
  nlohmann::ordered_json contacts = nlohmann::ordered_json::array();
  for (const Contact& c : m.contacts) {
    contacts.push_back({{"kind", c.kind}, {"geom", c.geom}, {"at_s", c.at_s}, {"end_s", c.end_s},
                        {"x_m", c.x_m}, {"y_m", c.y_m}, {"depth_m", c.depth_m}, {"speed_mps", c.speed_mps}});
  }
  j["contacts"] = contacts;
  j["min_clearance_m"] = m.min_clearance_m;
  j["route_distance_m"] = {{"mean", m.route_distance_mean_m}, {"max", m.route_distance_max_m}};
  j["final_goal_distance_m"] = m.final_goal_distance_m;
  j["localization"] = {{"mode", m.localization_mode},
                       {"registration", m.registration},
                       {"position_error_m", {{"mean", m.loc_error_mean_m}, {"std", m.loc_error_std_m}, {"max", m.loc_error_max_m}}},
                       {"heading_error_deg",
                        {{"mean", m.loc_heading_error_mean_deg}, {"std", m.loc_heading_error_std_deg}, {"max", m.loc_heading_error_max_deg}}},
                       {"plan_matches", {{"tracking", m.plan_matches}, {"tracking_accepted", m.plan_matches_accepted},
                                         {"global", m.global_matches}, {"global_accepted", m.global_matches_accepted}}},
                       {"door_signs", {{"sightings", m.sign_sightings}, {"fixes", m.sign_fixes},
                                       {"disagreements", m.sign_disagreements}}},
                       {"uncertain_s", m.uncertain_s},
                       {"confident_wrong_guidance_s", m.confident_wrong_guidance_s},
                       {"position_error_outside_recovery_max_m", m.loc_error_outside_recovery_max_m}};
  nlohmann::ordered_json recoveries = nlohmann::ordered_json::array();
  for (const Recovery& r : m.recoveries) {
    nlohmann::ordered_json one = {{"kind", r.kind}, {"at_s", r.at_s}, {"recovered", r.recovered}};
    if (r.recovered) {
      one["seconds"] = r.seconds;
      one["metres"] = r.metres;
    }
    recoveries.push_back(one);
  }
  j["localization"]["recoveries"] = recoveries;
  j["belt_cue_changes"] = m.belt_cue_changes;
  j["voice_messages"] = m.voice_messages;
  j["instant_goals"] = m.instant_goals;
  j["frames"] = m.frames;
  j["wall_time_s"] = m.wall_time_s;
  j["real_time_factor"] = m.real_time_factor;
  j["stage_wall_s"] = {{"render", m.stages.render_s},         {"localization", m.stages.localization_s},
                       {"perception", m.stages.perception_s}, {"prediction", m.stages.prediction_s},
                       {"guidance", m.stages.guidance_s},     {"physics", m.stages.physics_s},
                       {"other", m.stages.other_s},           {"head_camera", m.stages.head_camera_s},
                       {"sign_reading", m.stages.sign_reading_s}};
  j["sensors"] = {{"width", m.width},   {"height", m.height},       {"rate_hz", m.rate_hz},
                  {"model", m.sensor_model}, {"recording", m.recording}};
  j["seed"] = m.seed;
  j["door_signs"] = {{"head_camera", m.head_camera ? "on" : "off"},
                     {"head_width", m.head_width},
                     {"head_height", m.head_height},
                     {"head_frames", m.head_frames},
                     {"doors_met", m.doors_met},
                     {"doors_checked", m.doors_checked},
                     {"doors_matched", m.doors_matched},
                     {"mismatches", m.door_sign_mismatches},
                     {"signs_read", m.door_signs_read}};
  return j.dump(2) + "\n";
}

void WriteMetrics(const std::filesystem::path& path, const Metrics& m) {
  wf::WriteFileAtomically(path, MetricsToJson(m));
}

}  // namespace scenarios
