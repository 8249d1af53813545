// `wayfinder plan parse`: a floor-plan image becomes schema.json (and an overlay of what was found).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "navstack/plan_parser.h"
#include "scenarios/cli/command.h"

namespace wfcli {
namespace {

class PlanParseCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("image", image_, "floor-plan image (PNG, JPEG)")->required();
    app.add_option("--scale-m-per-px", options_.scale_m_per_px,
                   "metres per pixel, if known (it wins; else the door swings give it)");
    app.add_option("--door-leaf-m", options_.door_leaf_m, "door leaf length the scale estimate assumes, metres")
        ->capture_default_str();
    app.add_option("--out", out_, "schema JSON to write")->required();
    app.add_option("--overlay", overlay_, "PNG with the detections drawn on the plan");
    app.add_option("--min-char-px", options_.min_char_px, "smallest printed character height, px")
        ->capture_default_str();
    app.add_option("--max-char-px", options_.max_char_px, "largest printed character height, px")
        ->capture_default_str();
    app.add_flag("--list-texts", list_texts_, "print every text region read, with its confidence");
    app.footer("Example: wayfinder plan parse plan.png --scale-m-per-px 0.02 --out schema.json "
               "--overlay overlay.png");
  }

  int Run() override {
    if (!std::filesystem::is_regular_file(image_)) throw wf::InputError(image_ + ": no such image file");
    const cv::Mat image = cv::imread(image_, cv::IMREAD_UNCHANGED);
    if (image.empty()) throw wf::InputError(image_ + ": not a readable image (or empty)");
    cv::Mat img8 = image;
    if (image.depth() != CV_8U) image.convertTo(img8, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
    wf::EnsureWritableDirectory(std::filesystem::absolute(out_).parent_path());
    navstack::PlanParser parser(options_);
    const navstack::PlanParse parse = [&] {
      try {
        return parser.Parse(img8);
      } catch (const wf::InputError& e) {
        throw wf::InputError(image_ + ": " + e.what());  // name the file
      }
    }();
    if (list_texts_) {
      for (const auto& t : parse.texts) {
        std::printf("  %-8s %-12s conf %3.0f %s at %.0f,%.0f\n",
                    t.kind == navstack::TextRead::Kind::kRoom ? "room" : t.kind == navstack::TextRead::Kind::kLandmark ? "landmark" : "other",
                    t.text.c_str(), t.confidence, t.vertical ? "vertical" : "", t.centre_px.x(), t.centre_px.y());
      }
    }
    if (parse.schema.rooms().empty()) {
      throw wf::InputError(image_ + ": no room numbers found (" + std::to_string(parse.candidate_regions) +
                           " text candidates read); is this a floor plan?");
    }
    navstack::WriteSchema(out_, parse.schema);
    if (!overlay_.empty()) {
      std::vector<uchar> png;
      cv::imencode(".png", navstack::DrawPlanOverlay(img8, parse), png);
      wf::WriteFileAtomically(overlay_, png);
    }
    int doors = 0;
    for (const auto& r : parse.schema.rooms()) doors += r.door_px.has_value();
    const navstack::ScaleEstimate& e = parse.scale_estimate;
    if (e.m_per_px > 0) {
      std::printf("scale from %d door swings (leaf %.2f m): %.4f m/px (MAD %.4f, IQR %.4f-%.4f)%s\n", e.doors,
                  e.leaf_prior_m, e.m_per_px, e.mad_m_per_px, e.q25_m_per_px, e.q75_m_per_px,
                  parse.scale_source == navstack::ScaleSource::kUser ? "; using the given scale" : "; using it");
    } else {
      std::printf("scale: no door swing measured%s\n",
                  parse.scale_source == navstack::ScaleSource::kUser ? "; using the given scale" : "; routes in pixels");
    }
    const auto& t = parse.timings;
    std::printf("%s: %zu rooms (%d with doors), %zu landmarks, %zu graph nodes, %zu edges; deskew %.2f deg\n"
                "time %.0f ms: preprocess %.0f, edges %.0f, grouping %.0f, OCR %.0f (%d regions), doors %.0f "
                "(swing arcs %.1f), graph %.0f\nwrote %s\n",
                image_.c_str(), parse.schema.rooms().size(), doors, parse.schema.landmarks().size(),
                parse.schema.nodes().size(), parse.schema.edges().size(), parse.deskew_deg, t.total.count(),
                t.preprocess.count(), t.edges.count(), t.grouping.count(), t.ocr.count(), parse.candidate_regions,
                t.doors.count(), t.swing_fits.count(), t.graph.count(), out_.c_str());
    return 0;
  }

 private:
  std::string image_, out_, overlay_;
  bool list_texts_ = false;
  navstack::PlanParseOptions options_;
};

}  // namespace

WAYFINDER_COMMAND_GROUP("plan", "floor plans: parse into a semantic schema, route, evaluate");
WAYFINDER_COMMAND("plan parse", "floor-plan image -> semantic schema JSON (rooms, doors, hallway graph)",
                  PlanParseCommand);

}  // namespace wfcli
