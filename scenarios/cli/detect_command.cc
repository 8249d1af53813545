// `wayfinder detect signs`: the door-sign plates found in one photo (or a saved head frame) and what
// they read, as JSON, so that the reader (navstack::DoorSignReader) can be tried on real door photos.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "navstack/door_sign.h"
#include "scenarios/cli/command.h"

namespace wfcli {
namespace {

// Smaller images cannot hold a plate the reader reads (min_plate_height_px inside a border).
constexpr int kMinSidePx = 32;

// One reading a line, keys in the order of the format (text, confidence, box_px).
std::string SignsJson(const std::vector<navstack::SignReading>& readings) {
  if (readings.empty()) return "[]";
  std::string out = "[\n";
  for (size_t i = 0; i < readings.size(); ++i) {
    const navstack::SignReading& r = readings[i];
    const nlohmann::ordered_json j = {{"text", r.text},
                                      {"confidence", std::round(r.confidence * 10.0) / 10.0},
                                      {"box_px", {r.box_px.x, r.box_px.y, r.box_px.width, r.box_px.height}}};
    out += "    " + j.dump() + (i + 1 < readings.size() ? ",\n" : "\n");
  }
  return out + "  ]";
}

class DetectSignsCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    // A photo holds more four-cornered things than a head frame (doors, windows, posters): twice the
    // head camera's candidates are read.
    options_.max_plates = 8;
    app.add_option("--rgb", rgb_, "colour image (PNG, JPEG, ...)")->required();
    app.add_option("--json", json_, "also write the JSON to this file");
    app.add_option("--min-confidence", options_.min_confidence, "readings below this (0-100) are left out")
        ->capture_default_str();
    app.add_option("--max-plates", options_.max_plates, "candidates read, at most (those holding characters first, then the largest)")
        ->capture_default_str();
    app.add_flag("--rejected", rejected_, "also list the candidates read below --min-confidence (\"rejected\")");
    app.footer(
        "Prints {\"image\", \"width\", \"height\", \"signs\": [{\"text\", \"confidence\", \"box_px\": [x, y, w, h]}]},\n"
        "largest plate first; box_px is the plate's inside in the image's pixels.\n"
        "Example: wayfinder detect signs --rgb door.jpg --json signs.json");
  }

  int Run() override {
    if (!std::filesystem::is_regular_file(rgb_)) throw wf::InputError(rgb_ + ": no such image file");
    cv::Mat image = cv::imread(rgb_, cv::IMREAD_COLOR);
    if (image.empty()) throw wf::InputError(rgb_ + ": not a readable image (PNG, JPEG, ...)");
    if (image.cols < kMinSidePx || image.rows < kMinSidePx) {
      throw wf::InputError(rgb_ + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                           " px: too small, at least " + std::to_string(kMinSidePx) + " px a side expected");
    }
    const std::filesystem::path json_path = json_;
    if (!json_.empty()) wf::EnsureWritableDirectory(std::filesystem::absolute(json_path).parent_path());
    try {
      options_.Validate();
    } catch (const wf::InputError& e) {
      throw wf::InputError(std::string(e.what()) + " (--min-confidence, --max-plates)");
    }
    cv::Mat rgb;
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
    navstack::DoorSignReader reader(options_);
    std::vector<navstack::SignReading> low;
    const std::vector<navstack::SignReading> signs = reader.Read(rgb, rejected_ ? &low : nullptr);
    std::string text = "{\n  \"image\": " + nlohmann::json(rgb_).dump() + ",\n  \"width\": " +
                       std::to_string(image.cols) + ",\n  \"height\": " + std::to_string(image.rows) +
                       ",\n  \"signs\": " + SignsJson(signs);
    if (rejected_) text += ",\n  \"rejected\": " + SignsJson(low);
    text += "\n}\n";
    std::fputs(text.c_str(), stdout);
    if (!json_.empty()) wf::WriteFileAtomically(json_path, text);
    return 0;
  }

 private:
  std::string rgb_, json_;
  bool rejected_ = false;
  navstack::DoorSignReaderOptions options_;
};

}  // namespace

WAYFINDER_COMMAND_GROUP("detect", "landmark detectors on single images");
WAYFINDER_COMMAND("detect signs", "door-sign plates in one photo and their readings, JSON", DetectSignsCommand);

}  // namespace wfcli
