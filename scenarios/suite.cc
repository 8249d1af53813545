#include "scenarios/suite.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/text.h"
#include "worlds/plan_generator.h"

namespace scenarios {
namespace {

std::string Num(double v, const char* format = "%.3g") { return wf::FormatNumber(format, v); }

void CheckRange(const std::string& flag, const Range& r, double lo, double hi, bool lo_open) {
  const auto in = [&](double v) { return (lo_open ? v > lo : v >= lo) && v <= hi; };
  if (!in(r.min) || !in(r.max) || r.min > r.max) {
    throw wf::InputError(flag + " = " + Num(r.min) + "," + Num(r.max) + ": must be MIN,MAX with MIN <= MAX in " +
                         (lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + "]");
  }
}

std::string XmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') o += ' ';
        else o += c;
    }
  }
  return o;
}

}  // namespace

void SuiteGenerateOptions::Validate() const {
  const auto fail = [](const std::string& flag, double v, const std::string& want) {
    throw wf::InputError(flag + " = " + Num(v, "%.6g") + ": must be " + want);
  };
  if (floors < 1 || floors > 1000) fail("--floors", floors, "in [1, 1000]");
  if (episodes_per_floor < 1 || episodes_per_floor > 100) fail("--episodes-per-floor", episodes_per_floor, "in [1, 100]");
  if (rooms_min < 10 || rooms_min > 60) fail("--rooms-min", rooms_min, "in [10, 60]");
  if (rooms_max < rooms_min || rooms_max > 60) fail("--rooms-max", rooms_max, "in [--rooms-min, 60]");
  if (rooms_max - rooms_min < 1 && rooms_min % 2 != 0) fail("--rooms-min", rooms_min, "even, or below --rooms-max");
  CheckRange("--speed", speed_mps, 0, 3, true);
  CheckRange("--perception-sigma", perception_sigma_deg, 0, 60, false);
  CheckRange("--latency", latency_s, 0.05, 2, false);
  if (max_obstacles < 0 || max_obstacles > 10) fail("--max-obstacles", max_obstacles, "in [0, 10]");
  if (!(exit_start_fraction >= 0 && exit_start_fraction <= 1)) fail("--exit-starts", exit_start_fraction, "in [0, 1]");
  if (!(time_limit_s > 0 && time_limit_s <= 3600)) fail("--time-limit", time_limit_s, "in (0, 3600]");
}

std::string GenerateSuite(const SuiteGenerateOptions& o, const std::string& command_line) {
  o.Validate();
  static const char* kLayouts[] = {"double", "L", "T", "loop"};
  static const char* kStyles[] = {"solid", "double"};
  std::mt19937 rng(o.seed);
  const auto uniform = [&](const Range& r) { return std::uniform_real_distribution<double>(r.min, r.max)(rng); };
  const auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  std::ostringstream y;
  y << "# " << command_line << "\n"
    << "# Every episode is a scenario (the keys of a scenario file) with an id; edit, share and re-run with\n"
    << "# wayfinder suite run FILE.\n"
    << "description: \"" << o.floors << " floors x " << o.episodes_per_floor << " episodes, seed " << o.seed
    << "; walker speed " << Num(o.speed_mps.min) << "-" << Num(o.speed_mps.max) << " m/s, perception sigma "
    << Num(o.perception_sigma_deg.min) << "-" << Num(o.perception_sigma_deg.max) << " deg, latency "
    << Num(o.latency_s.min) << "-" << Num(o.latency_s.max) << " s, 0-" << o.max_obstacles << " obstacles\"\n"
    << "episodes:\n";
  for (int f = 0; f < o.floors; ++f) {
    worlds::PlanGeneratorOptions plan;
    plan.seed = static_cast<unsigned>(rng());
    plan.layout = kLayouts[f % 4];
    plan.wall_style = kStyles[(f / 4) % 2];
    const int lo = (o.rooms_min + 1) / 2, hi = o.rooms_max / 2;
    plan.rooms = 2 * std::uniform_int_distribution<int>(lo, std::max(lo, hi))(rng);
    const worlds::GeneratedPlan g = worlds::GeneratePlan(plan);
    std::vector<std::string> rooms;
    for (const worlds::Room& r : g.truth.rooms) {
      if (r.door_id >= 0) rooms.push_back(r.label);
    }
    int exits = 0;
    for (const worlds::Landmark& l : g.truth.landmarks) exits += l.kind == "EXIT";
    if (rooms.size() < 2) throw wf::InputError("suite generate: floor " + std::to_string(f) + " has fewer than 2 rooms with doors");
    for (int e = 0; e < o.episodes_per_floor; ++e) {
      const bool from_exit = exits == 1 && chance(o.exit_start_fraction);
      std::uniform_int_distribution<size_t> pick(0, rooms.size() - 1);
      const size_t start = pick(rng);
      size_t goal = pick(rng);
      while (goal == start) goal = pick(rng);
      char id[32];
      std::snprintf(id, sizeof(id), "f%02d_e%02d", f, e);
      y << "  - id: " << id << "\n"
        << "    world: {generate: {seed: " << plan.seed << ", layout: " << plan.layout << ", rooms: " << plan.rooms
        << ", style: " << plan.wall_style << "}}\n"
        << "    start: {label: \"" << (from_exit ? std::string("EXIT") : rooms[start]) << "\"}\n"
        << "    goal: \"" << rooms[goal] << "\"\n"
        << "    walker: {speed_mps: " << Num(uniform(o.speed_mps), "%.2f")
        << ", perception_sigma_deg: " << Num(uniform(o.perception_sigma_deg), "%.1f")
        << ", latency_s: " << Num(uniform(o.latency_s), "%.2f") << "}\n";
      const int n = std::uniform_int_distribution<int>(0, o.max_obstacles)(rng);
      if (n > 0) {
        y << "    obstacles:\n      items:\n";
        for (int i = 0; i < n; ++i) {
          // In the way: off the path's line by less than the body's width, so that one side is open;
          // beside it: near a wall, where a person passes without a turn.
          const bool in_way = i % 2 == 0;
          const double side = chance(0.5) ? 1.0 : -1.0;
          const double offset = side * (in_way ? uniform({0.15, 0.45}) : uniform({0.6, 0.8}));
          y << "        - {shape: cylinder, route_fraction: " << Num(uniform({0.25, 0.75}), "%.2f")
            << ", offset_m: " << Num(offset, "%.2f") << ", radius_m: " << Num(uniform({0.15, 0.25}), "%.2f")
            << ", height_m: 0.9}\n";
        }
      }
      y << "    time_limit_s: " << Num(o.time_limit_s, "%.0f") << "\n"
        << "    seed: " << static_cast<unsigned>(rng() % 1000000) << "\n";
    }
  }
  return y.str();
}

SuiteRun SuiteRunFromMetrics(const std::string& name, int exit_code, const nlohmann::json& j) {
  SuiteRun r;
  r.name = name;
  r.exit_code = exit_code;
  if (!j.is_object()) return r;
  r.has_metrics = true;
  r.outcome = j.value("outcome", "");
  if (j.contains("failed_criteria") && j["failed_criteria"].is_array()) {
    for (const auto& f : j["failed_criteria"]) {
      if (f.is_string()) r.failed_criteria.push_back(f.get<std::string>());
    }
  }
  r.success = j.value("success", false);
  if (j.contains("time_to_goal_s") && j["time_to_goal_s"].is_number()) r.time_to_goal_s = j["time_to_goal_s"].get<double>();
  r.spl = j.value("spl", 0.0);
  r.path_length_m = j.value("path_length_m", 0.0);
  r.sim_time_s = j.value("sim_time_s", 0.0);
  r.real_time_factor = j.value("real_time_factor", 0.0);
  r.obstacle_collisions = j.value("obstacle_collisions", 0);
  r.scrapes = j.value("scrapes", 0);
  r.voice_messages = j.value("voice_messages", 0);
  return r;
}

SuiteRun SuiteRunFromMetricsJson(const std::string& name, int exit_code, const std::string& text) {
  return SuiteRunFromMetrics(name, exit_code, nlohmann::json::parse(text, nullptr, false));
}

Range WilsonInterval(int k, int n) {
  if (n <= 0) return {0, 0};
  constexpr double z = 1.959963984540054;
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

SuiteTotals Aggregate(const std::vector<SuiteRun>& runs, double wall_time_s, int jobs) {
  SuiteTotals t;
  t.episodes = static_cast<int>(runs.size());
  t.wall_time_s = wall_time_s;
  t.jobs = jobs;
  int with_metrics = 0, successes = 0, obstacle = 0, scrapes = 0, messages = 0;
  double spl = 0, loop_s = 0;
  for (const SuiteRun& r : runs) {
    if (r.exit_code == 0) ++t.passed;
    else if (r.exit_code == 1) ++t.failed;
    else if (r.exit_code == 77) ++t.skipped;
    else ++t.errors;
    if (!r.has_metrics || r.exit_code == 77) continue;
    ++with_metrics;
    successes += r.success;
    spl += r.spl;
    obstacle += r.obstacle_collisions;
    scrapes += r.scrapes;
    messages += r.voice_messages;
    t.sim_time_s += r.sim_time_s;
    t.path_length_m += r.path_length_m;
    if (r.real_time_factor > 0) loop_s += r.sim_time_s / r.real_time_factor;
  }
  if (with_metrics > 0) {
    t.success_rate = static_cast<double>(successes) / with_metrics;
    t.success_rate_ci95 = WilsonInterval(successes, with_metrics);
    t.spl_mean = spl / with_metrics;
    t.obstacle_collisions_per_episode = static_cast<double>(obstacle) / with_metrics;
  }
  t.scrapes_per_100m = t.path_length_m > 0 ? 100.0 * scrapes / t.path_length_m : 0;
  t.messages_per_minute = t.sim_time_s > 0 ? messages / (t.sim_time_s / 60.0) : 0;
  t.real_time_factor = loop_s > 0 ? t.sim_time_s / loop_s : 0;
  t.episodes_per_core_hour = wall_time_s > 0 ? t.episodes / (wall_time_s * std::max(1, jobs) / 3600.0) : 0;
  return t;
}

std::string JunitXml(const std::string& suite_name, const std::vector<SuiteRun>& runs, double wall_time_s) {
  const SuiteTotals t = Aggregate(runs, wall_time_s, 1);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<testsuites tests=\"" << t.episodes << "\" failures=\"" << t.failed << "\" errors=\"" << t.errors
    << "\" skipped=\"" << t.skipped << "\" time=\"" << Num(wall_time_s, "%.3f") << "\">\n"
    << "  <testsuite name=\"" << XmlEscape(suite_name) << "\" tests=\"" << t.episodes << "\" failures=\"" << t.failed
    << "\" errors=\"" << t.errors << "\" skipped=\"" << t.skipped << "\" time=\"" << Num(wall_time_s, "%.3f")
    << "\">\n";
  for (const SuiteRun& r : runs) {
    x << "    <testcase classname=\"" << XmlEscape(suite_name) << "\" name=\"" << XmlEscape(r.name) << "\" time=\""
      << Num(r.sim_time_s, "%.3f") << "\"";
    if (r.exit_code == 0) {
      x << "/>\n";
      continue;
    }
    x << ">\n";
    if (r.exit_code == 77) {
      x << "      <skipped message=\"needs ../shared/data, which is absent\"/>\n";
    } else if (r.exit_code == 1) {
      std::string all;
      for (const std::string& f : r.failed_criteria) all += (all.empty() ? "" : "; ") + f;
      x << "      <failure message=\"" << XmlEscape(all.empty() ? r.outcome : all) << "\" type=\"criteria\">"
        << XmlEscape(r.outcome) << "</failure>\n";
    } else {
      x << "      <error message=\"exit status " << r.exit_code << "\" type=\"" << (r.exit_code == 2 ? "bad_input" : "run")
        << "\"/>\n";
    }
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

}  // namespace scenarios
