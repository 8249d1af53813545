// Floor-plan image -> semantic schema (the paper's "visual semantic parameterization").
//
// Stages (timed separately): preprocess (grey, deskew by the dominant wall direction, adaptive ink
// threshold), edges (Canny, edge pixels connected with the ink under them, a box per component),
// grouping (glyph fragments stacked on each other joined; character-size boxes chained into runs of
// >= 3 in a row or a column: the paper's triplet rule extended; a box of 3-5 touching characters
// counts as a run when its middle line crosses edges like text), OCR (tesseract on each candidate
// region only: ink outside the region's characters removed, thresholded no lighter than 45 % from ink
// to paper, thin strokes thickened to about a tenth of the height), doors (the D-shape: the door's swept sector is hallway
// space reaching into the room's rectangle; gap, hinge, anchor), graph (hallway free space thinned to
// a skeleton, simplified to junctions, corners, anchors and landmarks, with lengths). The scale, when
// not given, comes from the door swings: a circle fitted to each swing's arc is one leaf long.
//
// Snapshots: a photographed sheet (the posted plan: a bright quadrilateral on a darker background) is
// found and warped to a rectangle (homography), then any remaining rotation is undone. Output pixels
// are those of the input image (both are undone); graph edge lengths are in working (rectified) pixels.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "navstack/ocr.h"
#include "navstack/schema.h"

namespace navstack {

struct PlanParseOptions {
  double scale_m_per_px = 0.0;   // 0 = unknown (estimated from the door swings); > 0 wins over the estimate
  // The length of one door leaf, metres: the prior the scale estimate divides the swings' radii by.
  // 0.90 m sits between the generated plans' leaves (0.9-1.0 m, as wide as the gap) and the CMU-Q CS
  // plan's drawn arcs (about 43 px at 0.02 m/px = 0.86 m, in gaps of 45-47 px): on both the estimate
  // is within 5 %. A building whose leaves are 0.8 m (older stock) or 1.0 m (accessible doors) comes
  // out 12 % too coarse (m/px too large) or 10 % too fine.
  double door_leaf_m = 0.90;
  int min_char_px = 8;           // printed character height range, pixels
  int max_char_px = 120;
  double max_deskew_deg = 8.0;   // rotations beyond this are left alone
  bool rectify_sheet = true;     // a photographed sheet (bright quad on a darker background) is warped flat
  float min_ocr_confidence = 40.0f;   // [0, 100]: below it a reading counts only when exact
  float sure_ocr_confidence = 90.0f;  // [min_ocr_confidence, 100]: a valid reading this sure ends the search
  OcrOptions ocr;
  void Validate() const;  // throws wf::InputError naming the field, e.g. plan.min_char_px
};

struct PlanParseTimings {
  using Ms = std::chrono::duration<double, std::milli>;
  Ms preprocess{0}, edges{0}, grouping{0}, ocr{0}, doors{0}, graph{0}, total{0};
  Ms swing_fits{0};  // part of doors: the arcs fitted for the scale estimate
};

// The plan's scale from its own door swings: each single leaf's arc radius (DoorRead::leaf_px), in
// working pixels, read as PlanParseOptions::door_leaf_m. Leaves more than 25 % from the median leaf
// (a double door's, a misfit) are left out. m_per_px = 0 when no swing was measured. Metres per
// working pixel: the image's own on a clean plan, the rectified sheet's on a photographed one (the
// unit of the graph's edge lengths, so route lengths times the scale are metres either way).
struct ScaleEstimate {
  double m_per_px = 0.0;      // median over the doors used
  double mad_m_per_px = 0.0;  // median absolute deviation from it
  double q25_m_per_px = 0.0, q75_m_per_px = 0.0;
  int doors = 0;              // leaves used
  int doors_rejected = 0;     // measured, but too far from the median
  double leaf_prior_m = 0.0;
};

enum class ScaleSource { kNone, kUser, kDoors };

// One text region the parser read (for overlays and evaluation).
struct TextRead {
  enum class Kind { kRoom, kLandmark, kOther };
  Kind kind = Kind::kOther;
  std::string text;       // normalised: the room label or the landmark's printed word
  std::string landmark;   // canonical landmark kind when kind == kLandmark
  float confidence = 0.0f;
  bool vertical = false;
  std::vector<cv::Point2d> box_px;  // 4 corners in input pixels
  Eigen::Vector2d centre_px{0, 0};
};

struct DoorRead {
  std::string room;
  Eigen::Vector2d door_px{0, 0}, hinge_px{0, 0}, latch_px{0, 0}, entry_px{0, 0};
  // The swing as measured in working pixels (the rectified, deskewed image the graph's lengths are
  // in): the opening along the wall and the sector's depth from the wall's face; a double door's
  // sector is deep at both ends.
  double gap_px = 0.0, depth_px = 0.0;
  // The swing's arc fitted to the sector: its radius (one leaf's length; 0 = no arc fitted) and
  // the fit's RMS residual, working pixels.
  double leaf_px = 0.0, arc_rms_px = 0.0;
  bool double_leaf = false;
  bool inward = true;  // the sector is hallway space reaching into the room (else room space bulging out)
};

struct PlanParse {
  Schema schema;
  std::vector<TextRead> texts;
  std::vector<DoorRead> doors;
  std::vector<DoorRead> swings;  // every door measured: the rooms' and the landmark spaces' (STAIRS, MEN...)
  ScaleEstimate scale_estimate;  // always made, also when the user gave the scale
  ScaleSource scale_source = ScaleSource::kNone;  // where the schema's scale came from (the user's wins)
  double deskew_deg = 0.0;  // rotation that was undone
  bool rectified = false;   // a photographed sheet was found and its perspective undone
  int candidate_regions = 0;
  PlanParseTimings timings;
};

// Holds the OCR engine, so that many plans can be parsed with one initialisation. Not thread-safe.
class PlanParser {
 public:
  // Throws wf::InputError for bad options, wf::EnvironmentError when tesseract cannot start.
  explicit PlanParser(const PlanParseOptions& options = {});
  ~PlanParser();
  // `image`: CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA, composited on white). Throws wf::InputError
  // when it is empty, of another type, or smaller than MinPlanSidePx on a side (too small to hold a
  // room number and its room). A plan without readable text gives a schema without rooms.
  PlanParse Parse(const cv::Mat& image);

 private:
  PlanParseOptions options_;
  std::unique_ptr<TextReader> reader_;
};

// The smallest width and height a plan image may have: a room around a number of three characters
// of the smallest printed height, about 4 * options.min_char_px.
int MinPlanSidePx(const PlanParseOptions& options);

// Detections drawn on the image (rooms green, landmarks blue, doors red with hinge, entries orange,
// hallway graph cyan), like the paper's Fig. 2. Returns a BGR image.
cv::Mat DrawPlanOverlay(const cv::Mat& image, const PlanParse& parse);

// The scale from measured swings (PlanParse::swings) and a leaf length in metres; see ScaleEstimate.
ScaleEstimate EstimateScale(const std::vector<DoorRead>& swings, double leaf_m);

// Canonical landmark kind for a read word ("Hallway" -> "HALLWAY", "ELEVAT0R" -> "ELEVATOR"; a word
// of 4 letters or more without its last or first one, "EXI", "XIT" -> "EXIT"; the first half or more, 4 letters at
// least, of a word of 7 letters or more, "entr" -> "ENTRANCE"), or empty.
std::string LandmarkKind(const std::string& word);
// A room label from read text ("1013", "1O13" -> "1013", "B120"), or empty when it is not one.
std::string RoomLabel(const std::string& text);

}  // namespace navstack
