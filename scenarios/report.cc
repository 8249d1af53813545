#include "scenarios/report.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "sensors/depth_io.h"

namespace scenarios {
namespace {

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

}  // namespace

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[v >> 18]; out += k[(v >> 12) & 63]; out += k[(v >> 6) & 63]; out += k[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += k[v >> 18]; out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

cv::Mat DrawTrajectory(const ReportInput& in) {
  // Upscale small plans so that numbers stay legible.
  const double zoom = in.plan_bgr.cols < 1400 ? 2.0 : 1.0;
  cv::Mat img;
  cv::resize(in.plan_bgr, img, cv::Size(), zoom, zoom, cv::INTER_LINEAR);
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  // Fade the plan so overlays stand out.
  img = img * 0.55 + cv::Scalar(115, 115, 115);
  auto px = [&](const Eigen::Vector2d& m) {
    return cv::Point(static_cast<int>(std::lround(m.x() / in.scale_m_per_px * zoom)),
                     static_cast<int>(std::lround((in.image_height - 1 - m.y() / in.scale_m_per_px) * zoom)));
  };
  const double m_px = zoom / in.scale_m_per_px;  // pixels per metre
  const int thick = std::max(2, static_cast<int>(std::lround(0.08 * m_px)));
  const double font = std::max(0.45, 0.018 * m_px);
  const cv::Scalar blue(200, 90, 20), orange(0, 140, 255), red(40, 40, 220), green(40, 160, 40), black(0, 0, 0);
  for (const ReportObstacle& o : in.obstacles) {
    std::vector<cv::Point> pts;
    for (const Eigen::Vector2d& q : o.outline_m) pts.push_back(px(q));
    cv::fillConvexPoly(img, pts, red, cv::LINE_AA);
  }
  for (size_t i = 1; i < in.route_m.size(); ++i) cv::line(img, px(in.route_m[i - 1]), px(in.route_m[i]), blue, thick, cv::LINE_AA);
  // Walked path, coloured by time from green to dark green, with step numbers every 5 s.
  for (size_t i = 1; i < in.samples.size(); ++i) {
    cv::line(img, px(in.samples[i - 1].xy_m), px(in.samples[i].xy_m), green, std::max(2, thick - 1), cv::LINE_AA);
  }
  // Where the stack believed the walker was (sensed localisation only): gaps where it was lost.
  const bool sensed = in.metrics.localization_mode != "oracle";
  const cv::Scalar magenta(200, 40, 200);
  if (sensed) {
    for (size_t i = 1; i < in.samples.size(); ++i) {
      if (!in.samples[i - 1].estimate_valid || !in.samples[i].estimate_valid) continue;
      cv::line(img, px(in.samples[i - 1].estimate_m), px(in.samples[i].estimate_m), magenta, std::max(1, thick / 2),
               cv::LINE_AA);
    }
  }
  int step = 0;
  double next_t = 0;
  for (const ReportSample& s : in.samples) {
    if (s.t_s + 1e-9 < next_t) continue;
    next_t += 5.0;
    const cv::Point c = px(s.xy_m);
    cv::circle(img, c, thick + 2, green, -1, cv::LINE_AA);
    const std::string label = std::to_string(step++);
    cv::putText(img, label, c + cv::Point(thick + 3, -thick - 3), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), 4, cv::LINE_AA);
    cv::putText(img, label, c + cv::Point(thick + 3, -thick - 3), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(20, 100, 20), 2, cv::LINE_AA);
  }
  for (size_t i = 0; i < in.route_m.size(); ++i) {
    const cv::Point c = px(in.route_m[i]);
    cv::circle(img, c, thick * 2 + 3, orange, -1, cv::LINE_AA);
    cv::circle(img, c, thick * 2 + 3, black, 1, cv::LINE_AA);
    char label[24];  // snprintf, not "G" + to_string: GCC 12 warns falsely (-Wrestrict) on that
    std::snprintf(label, sizeof(label), "G%zu", i);
    cv::putText(img, label, c + cv::Point(-thick * 2, thick * 2 + 3 + static_cast<int>(22 * font)), cv::FONT_HERSHEY_SIMPLEX, font,
                cv::Scalar(255, 255, 255), 4, cv::LINE_AA);
    cv::putText(img, label, c + cv::Point(-thick * 2, thick * 2 + 3 + static_cast<int>(22 * font)), cv::FONT_HERSHEY_SIMPLEX, font,
                cv::Scalar(0, 90, 200), 2, cv::LINE_AA);
  }
  // Obstacle collisions and wall scrapes apart: a cross on a white halo, so that it shows on a wall.
  const cv::Scalar scrape(0, 170, 200);  // dark yellow
  for (const Contact& c : in.metrics.contacts) {
    const cv::Point q = px(Eigen::Vector2d(c.x_m, c.y_m));
    cv::drawMarker(img, q, cv::Scalar(255, 255, 255), cv::MARKER_TILTED_CROSS, thick * 6, thick + 3, cv::LINE_AA);
    cv::drawMarker(img, q, c.kind == "obstacle" ? red : scrape, cv::MARKER_TILTED_CROSS, thick * 6, thick, cv::LINE_AA);
  }
  cv::drawMarker(img, px(in.start_m), black, cv::MARKER_TRIANGLE_UP, thick * 8, thick, cv::LINE_AA);
  cv::circle(img, px(in.goal_m), static_cast<int>(in.goal_radius_m * m_px), black, thick, cv::LINE_AA);
  // Legend and title in a band on top.
  const int band = static_cast<int>(110 * std::max(1.0, font / 0.6));
  cv::Mat out(img.rows + band, img.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  img.copyTo(out(cv::Rect(0, band, img.cols, img.rows)));
  const double lf = std::max(0.6, font);
  cv::putText(out, in.title + (in.metrics.passed ? "  PASS" : "  FAIL") + " (" + in.metrics.outcome + ")",
              cv::Point(10, static_cast<int>(30 * lf / 0.6)), cv::FONT_HERSHEY_SIMPLEX, lf, black, 2, cv::LINE_AA);
  int x = 10;
  const int y = static_cast<int>(75 * lf / 0.6);
  auto item = [&](const cv::Scalar& c, const std::string& t) {
    cv::rectangle(out, cv::Rect(x, y - 16, 30, 16), c, -1);
    cv::putText(out, t, cv::Point(x + 38, y), cv::FONT_HERSHEY_SIMPLEX, lf * 0.8, black, 1, cv::LINE_AA);
    int base = 0;
    x += 50 + cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, lf * 0.8, 1, &base).width;
  };
  item(blue, "parsed route");
  item(orange, "instant goals G0..");
  item(green, "walked (numbers every 5 s)");
  if (sensed) item(magenta, "believed (" + in.metrics.localization_mode + ")");
  item(red, "obstacles, obstacle hits (x)");
  item(scrape, "wall scrapes (x)");
  item(black, "start / goal radius");
  return out;
}

void WriteTrajectoryPng(const std::filesystem::path& path, const ReportInput& in) {
  sensors::WriteImageAtomically(path, DrawTrajectory(in));
}

void WriteReportHtml(const std::filesystem::path& path, const ReportInput& in, const std::filesystem::path& png) {
  const Metrics& m = in.metrics;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Wayfinder run: " << Escape(m.scenario)
    << "</title>\n<style>body{font-family:sans-serif;margin:20px;max-width:1400px}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}.pass{color:#080}.fail{color:#c00}"
       "img{max-width:100%;border:1px solid #ccc}pre{background:#f6f6f6;padding:8px;overflow-x:auto}</style></head><body>\n";
  h << "<h1>" << Escape(in.title) << " <span class=\"" << (m.passed ? "pass\">PASS" : "fail\">FAIL") << "</span></h1>\n";
  h << "<p>Outcome: <b>" << Escape(m.outcome) << "</b>" << (m.completed ? "" : " (run incomplete)")
    << ". Localisation: <b>" << Escape(m.localization_mode) << "</b> ("
    << (m.localization_mode == "oracle" ? "the stack read the walker's true pose"
        : m.localization_mode == "full"
            ? "visual odometry from the walker's start label (within metres, heading unknown), corrected by plan matches "
              "and door signs; the magenta path is what the stack believed"
        : m.localization_mode == "vo+plan"
            ? "visual odometry from the true start pose, corrected by plan matches; the magenta path is what the stack believed"
            : "visual odometry from the true start pose; the magenta path is what the stack believed")
    << "; " << Escape(m.registration) << ").</p>\n";
  for (const std::string& f : m.failed_criteria) h << "<p class=\"fail\">failed: " << Escape(f) << "</p>\n";
  h << "<h2>Pass criteria</h2><table><tr><th>criterion</th><th>expected</th><th>actual</th><th></th></tr>\n";
  for (const Criterion& c : m.criteria) {
    h << "<tr><td>" << Escape(c.name) << "</td><td>" << Escape(c.expected) << "</td><td>" << Escape(c.actual)
      << "</td><td class=\"" << (c.passed ? "pass\">pass" : "fail\">FAIL") << "</td></tr>\n";
  }
  h << "</table>\n";
  h << "<h2>Metrics</h2><table>\n";
  auto row = [&](const std::string& k, const std::string& v) { h << "<tr><th>" << k << "</th><td>" << Escape(v) << "</td></tr>\n"; };
  char b[128];
  auto f = [&](double v, const char* fmt = "%.2f") { std::snprintf(b, sizeof(b), fmt, v); return std::string(b); };
  row("success", m.success ? "yes" : "no");
  row("time to goal (s)", m.time_to_goal_s < 0 ? "-" : f(m.time_to_goal_s));
  row("path length (m)", f(m.path_length_m));
  row("optimal length (m)", f(m.optimal_length_m));
  row("SPL", f(m.spl, "%.3f"));
  row("obstacle collisions", std::to_string(m.obstacle_collisions));
  row("wall and door-jamb scrapes", std::to_string(m.scrapes) + " (" + f(m.scrapes_per_100m, "%.1f") + " per 100 m)");
  row("min clearance (m)", f(m.min_clearance_m));
  row("distance from route mean / max (m)", f(m.route_distance_mean_m) + " / " + f(m.route_distance_max_m));
  row("localisation error mean / std / max (m)", f(m.loc_error_mean_m, "%.3f") + " / " + f(m.loc_error_std_m, "%.3f") + " / " + f(m.loc_error_max_m, "%.3f"));
  // The start from a label and each fault are windows the stack is expected to be lost in (the
  // walker is held): the max outside them is what guidance could have acted on.
  if (!m.recoveries.empty()) {
    row("localisation error max outside the start and fault windows (m)", f(m.loc_error_outside_recovery_max_m, "%.3f"));
  }
  if (m.localization_mode == "vo+plan" || m.localization_mode == "full") {
    row("plan matches accepted", std::to_string(m.plan_matches_accepted) + " of " + std::to_string(m.plan_matches) +
                                     " tracking, " + std::to_string(m.global_matches_accepted) + " of " +
                                     std::to_string(m.global_matches) + " global");
    if (m.localization_mode == "full") {
      row("door-sign fixes", std::to_string(m.sign_fixes) + " of " + std::to_string(m.sign_sightings) + " plates read (" +
                                 std::to_string(m.sign_disagreements) + " disagreed with the pose)");
    }
    row("walker held, pose not sure (s)", f(m.uncertain_s, "%.1f"));
    row("confident wrong guidance (s)", f(m.confident_wrong_guidance_s, "%.1f"));
    for (const Recovery& r : m.recoveries) {
      if (r.kind == "start") {
        row("start found from the label",
            r.recovered ? "after " + f(r.seconds, "%.1f") + " s and " + f(r.metres, "%.1f") + " m walked" : "never");
        continue;
      }
      row(r.kind + " at " + f(r.at_s, "%.1f") + " s",
          r.recovered ? "recovered " + f(r.seconds, "%.1f") + " s and " + f(r.metres, "%.1f") + " m after it" : "not recovered");
    }
  }
  row("belt cue changes", std::to_string(m.belt_cue_changes));
  row("voice messages", std::to_string(m.voice_messages));
  row("instant goals", std::to_string(m.instant_goals));
  row("frames", std::to_string(m.frames) + " at " + std::to_string(m.width) + "x" + std::to_string(m.height) + ", " + f(m.rate_hz, "%.0f") + " Hz, " + m.sensor_model + " depth" +
                    (m.recording == "off" ? std::string() : ", recorded as " + m.recording));
  if (m.head_camera) {
    row("door signs", std::to_string(m.doors_met) + " doors met, " + std::to_string(m.doors_checked) + " looked at, " +
                          std::to_string(m.doors_matched) + " read right, " + std::to_string(m.door_sign_mismatches) +
                          " wrong (sign plates read: " + std::to_string(m.door_signs_read) + ")");
    row("head camera", std::to_string(m.head_frames) + " frames at " + std::to_string(m.head_width) + "x" +
                           std::to_string(m.head_height) + ", asked for near door goals");
  } else {
    row("head camera", "off");
  }
  row("wall time (s)", f(m.wall_time_s));
  row("real-time factor", f(m.real_time_factor) + "x");
  row("stage wall time (s)", "render " + f(m.stages.render_s) + ", perception " + f(m.stages.perception_s) + ", prediction " +
                                 f(m.stages.prediction_s) + ", guidance " + f(m.stages.guidance_s) + ", physics " + f(m.stages.physics_s) +
                                 ", head camera " + f(m.stages.head_camera_s) + ", sign reading " + f(m.stages.sign_reading_s));
  h << "</table>\n<h2>Trajectory</h2>\n<img alt=\"trajectory\" src=\"data:image/png;base64," << Base64(wf::ReadWholeFile(png)) << "\">\n";
  // Plot: distance from route and cue error over time, as inline SVG.
  if (!in.samples.empty()) {
    const double T = std::max(1.0, in.samples.back().t_s);
    double dmax = 0.5;
    for (const ReportSample& s : in.samples) dmax = std::max(dmax, s.route_distance_m);
    const int W = 900, H = 220;
    h << "<h2>Over time</h2><svg width=\"" << W << "\" height=\"" << 2 * H + 40 << "\" style=\"border:1px solid #ccc\">\n";
    auto poly = [&](int y0, double lo, double hi, auto value, const char* colour, const char* title) {
      h << "<text x=\"5\" y=\"" << y0 + 15 << "\" font-size=\"13\">" << title << " [" << f(lo, "%.1f") << ", " << f(hi, "%.1f")
        << "] over 0.." << f(T, "%.0f") << " s</text><polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.5\" points=\"";
      for (const ReportSample& s : in.samples) {
        const double v = std::clamp((value(s) - lo) / (hi - lo), 0.0, 1.0);
        h << f(s.t_s / T * (W - 20) + 10, "%.1f") << "," << f(y0 + 20 + (1 - v) * (H - 30), "%.1f") << " ";
      }
      h << "\"/>\n";
    };
    poly(0, 0, dmax, [](const ReportSample& s) { return s.route_distance_m; }, "#1565c0", "distance from route (m)");
    poly(H + 20, -180, 180, [](const ReportSample& s) { return s.cue_error_deg; }, "#e65100", "cue heading minus body heading (deg)");
    h << "</svg>\n";
    if (m.localization_mode != "oracle") {
      // The paper's Fig. 7: localisation error over time, with the localizer's confidence; shaded where
      // guidance held the walker because the pose was not sure.
      double emax = 1.0;
      for (const ReportSample& s : in.samples) emax = std::max(emax, s.loc_error_m);
      h << "<h2>Localisation over time</h2><svg width=\"" << W << "\" height=\"" << 2 * H + 40
        << "\" style=\"border:1px solid #ccc\">\n";
      for (size_t i = 0; i < in.samples.size(); ++i) {
        if (!in.samples[i].uncertain) continue;
        size_t j = i;
        while (j + 1 < in.samples.size() && in.samples[j + 1].uncertain) ++j;
        const double x0 = in.samples[i].t_s / T * (W - 20) + 10, x1 = in.samples[j].t_s / T * (W - 20) + 10;
        h << "<rect x=\"" << f(x0, "%.1f") << "\" y=\"0\" width=\"" << f(std::max(1.0, x1 - x0), "%.1f") << "\" height=\""
          << 2 * H + 40 << "\" fill=\"#ffcdd2\"><title>held: position not sure</title></rect>\n";
        i = j;
      }
      poly(0, 0, emax, [](const ReportSample& s) { return s.loc_error_m; }, "#6a1b9a", "position error (m)");
      poly(H + 20, 0, 1, [](const ReportSample& s) { return s.confidence; }, "#2e7d32", "confidence (red: walker held)");
      h << "</svg>\n";
    }
  }
  h << "<h2>Voice messages</h2><table><tr><th>time (s)</th><th>message</th><th>audio</th></tr>\n";
  for (const SpokenMessage& s : in.messages) {
    h << "<tr><td>" << f(std::chrono::duration<double>(s.time).count()) << "</td><td>" << Escape(s.text) << "</td><td>";
    if (!s.wav.empty() && std::filesystem::exists(s.wav)) {
      h << "<audio controls src=\"data:audio/wav;base64," << Base64(wf::ReadWholeFile(s.wav)) << "\"></audio>";
    } else {
      h << "(no audio)";
    }
    h << "</td></tr>\n";
  }
  h << "</table>\n<h2>Event log</h2><pre>" << Escape(in.events_log) << "</pre>\n</body></html>\n";
  wf::WriteFileAtomically(path, h.str());
}

}  // namespace scenarios
