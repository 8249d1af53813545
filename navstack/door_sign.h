// Door signs read from the head camera: where the route reaches a room's door, the stack asks for one
// head-camera RGB frame now and then, finds the sign plates in it and reads their text, and tells the
// walker whether the sign beside the door names the room they are looking for.
//
// `DoorSignReader` (pure image work), for head frames and for whole photos alike: a plate is found as
// a convex, four-cornered region ringed by pixels darker than it (its own border ring, or the wall
// beside a plate lighter than the wall), in the image and in its negative (light text on a dark
// plate); a photo is searched scaled down to `find_max_side_px` and read at full size. Candidates
// with characters inside are read first (a door or a window is four-cornered too, and larger), then
// the largest, up to `max_plates`; one that does not read is tried once more in another outline
// found for it (a ring's inside rather than its outside). Each plate is
// rectified by a homography to an upright plate (a plate seen obliquely is foreshortened: it is
// stretched back to at least `min_plate_aspect`), its border cropped, turned dark-on-light when its
// text is the lighter (the minority of its pixels; a glare spot on such a dark plate, wide where
// strokes are thin, is then taken out by a black top-hat), flattened against glare (stretched
// between the local darkest and lightest), cleared of border remnants along its edges, and its one line read by
// navstack::TextReader. Lines of characters that no plate read covers (numbers on a door, a plate as
// pale as its wall, a plate of two lines) are read too, up to `max_text_lines`. Kept: readings of at
// least `min_confidence` that look like sign text (a number, capitals, or a capitalised word of four
// letters or more), from candidates not cut by the image's edge. Read rates on the variety of
// worlds::VariedSignStyle: tests/door_sign/sign_variety_test.cc.
//
// `DoorSignCheck` (the policy): given the pose estimate and the route's instant goals, it asks for a
// head frame (`Update`) when the current goal is a door goal ("door of 606", "in front of the door of
// 606") and a sign beside that door could be in view: a place `sign_offset_m` to either side of the
// door along its wall is within `ask_within_m` and within `max_bearing_deg` of the heading. Frames
// come while the walker nears the door down the corridor (the sign ahead beside the path, seen
// obliquely: plates 66 degrees from their face still read, door_sign_sim_test) and when they turn
// to the door. The wall is taken as square to the line from the approach goal to the door goal (it
// may lie 20 degrees off: no test of obliqueness rests on it); without an approach goal the door
// itself must lie within `max_bearing_deg`. At most `max_frames_per_door` frames per door, at least
// `min_interval_s` apart and `min_move_m` or `min_turn_deg` from the pose of the last one. `Consume` takes the frame: of the plates read, only those whose estimated
// place (range from the plate's known height in the image, bearing from its centre) is within
// `max_sign_from_door_m` of the door, and within `max_height_error_m` of `sign_height_m`, count (a
// neighbouring door's sign, a landmark sign or a pattern on the floor does not). Verdict per door,
// once: kSignMatches as soon as a counted plate reads the door's room; kSignMismatch ("The sign here
// reads 605, not 606") when the frames are spent, or the route has moved past the door, and a counted
// plate read something else; kSignUnreadable then when no counted plate was read at all.
//
// Messages come from one mapping, `AnnounceSign`, in the manner of navstack::Announce (guidance.h).
// Frames: world plane metres, headings counter-clockwise from +x; the head camera looks level along
// the heading (its image x axis to the walker's right). Not thread-safe (one TextReader inside).
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "navstack/guidance.h"
#include "navstack/localization.h"
#include "navstack/ocr.h"
#include "sensors/camera_intrinsics.h"

namespace navstack {

struct DoorSignReaderOptions {
  int min_plate_height_px = 14;    // [6, 1000]: smaller plates (inner height) are not read
  double min_plate_aspect = 1.5;   // [0.5, 5]: rectified plates are at least this wide per height
  double max_image_aspect = 4.0;   // (0, 10]: candidates wider than this per height are not plates
  double min_image_aspect = 0.35;  // (0, max): ... nor narrower (a plate seen almost edge-on)
  int read_height_px = 64;         // [24, 256]: plates are rectified to this height for OCR
  int max_plates = 4;              // [1, 32]: the largest candidates of a frame are read, no more
  int max_text_lines = 2;          // [0, 32]: lines of characters with no plate outline found
                                   // around them (numbers on a door, a plate as pale as its wall)
                                   // read besides, largest first
  int find_max_side_px = 1280;     // [320, 8192]: larger images (photos) are scaled down to this
                                   // longer side to find plates, which are read at full size
  float min_confidence = 80.0f;    // [0, 100]: readings below this are dropped (plates read 95+;
                                   // floor tiles and wall marks that pass as plates read below 75)
  OcrOptions ocr;
  void Validate() const;           // throws wf::InputError naming the field (door_sign.reader.*)
};

struct SignReading {
  std::string text;          // as read, whitespace removed
  float confidence = 0.0f;   // tesseract's, 0..100
  cv::Rect box_px;           // the plate's inner area (inside the border) in the image
  double plate_height_px = 0.0;  // mean height of the plate's left and right edges, pixels
  bool text_only = false;        // a line of text with no plate outline around it (box_px: the
                                 // line with a margin; plate_height_px: that box's height)
};

class DoorSignReader {
 public:
  // Creates its tesseract engine (~0.1 s): create one and reuse it. Throws wf::InputError for bad
  // options, wf::EnvironmentError when tesseract cannot start.
  explicit DoorSignReader(const DoorSignReaderOptions& options = {});
  ~DoorSignReader();
  DoorSignReader(const DoorSignReader&) = delete;
  DoorSignReader& operator=(const DoorSignReader&) = delete;

  // Plates read in `rgb` (CV_8UC3, either channel order), largest first; empty when none was read.
  // With `rejected`, the candidates read below min_confidence (or as nothing) are added to it.
  std::vector<SignReading> Read(const cv::Mat& rgb, std::vector<SignReading>* rejected = nullptr);
  const DoorSignReaderOptions& options() const { return options_; }

 private:
  DoorSignReaderOptions options_;
  std::unique_ptr<TextReader> text_;
};

enum class SignOutcome { kSignMatches, kSignMismatch, kSignUnreadable };
const char* SignOutcomeName(SignOutcome outcome);  // "door_sign_matches", "door_sign_mismatch", ...

struct SignEvent {
  SignOutcome outcome = SignOutcome::kSignUnreadable;
  std::string expected;  // the room the door goal names
  std::string read;      // what the sign reads (empty when unreadable)
  std::string message;   // what is spoken (never empty)
};
// The one mapping from sign outcomes to messages: "Door sign reads 606", "The sign here reads 605,
// not 606", "I could not read the door sign".
SignEvent AnnounceSign(SignOutcome outcome, const std::string& expected, const std::string& read);

struct DoorSignCheckOptions {
  double ask_within_m = 3.5;          // (0, 10]: frames are asked for this close to a sign's place
  double sign_offset_m = 0.75;        // [0, 3]: signs hang this far beside the door's centre
                                      // (worlds: half a 0.9 m door + 0.12 m + half a plate)
  double max_bearing_deg = 24.0;      // (0, 180]: a sign place this close to the heading is in view
                                      // (the head camera's half view is 27.75 degrees at 4:3)
  int max_frames_per_door = 16;       // [1, 100]: a frame costs ~25 ms (render 640x480 + OCR)
  double min_interval_s = 0.2;        // [0, 10]: between two frames asked for
  double min_move_m = 0.3;            // [0, 5]: ... and the walker moved this far since the last
  double min_turn_deg = 10.0;         // [0, 180]: ... or turned this far (a standing walker's view
                                      // does not change: frames are spread over the approach)
  double plate_height_m = 0.19;       // (0, 2]: height of a plate's inside (worlds: 0.20 m plates
                                      // with a 5 mm border)
  double max_sign_from_door_m = 1.6;  // (0, 10]: plates estimated farther from the door are others'
  int min_mismatch_reads = 2;         // [1, 100]: a wrong text must be read this often to be spoken
  double head_camera_height_m = 1.6;  // [0, 3]: the head camera above the floor, looking level
  double sign_height_m = 1.5;         // [0, 3]: door signs' centre above the floor (worlds: 1.5 m)
  double max_height_error_m = 0.4;    // [0, 3]: plates estimated farther off that height are not
                                      // door signs (landmark signs hang 0.5 m higher)
  DoorSignReaderOptions reader;
  void Validate() const;              // throws wf::InputError naming the field (door_sign.*)
};

struct SignCheckStep {
  bool wants_frame = false;          // render (or grab) one head frame and pass it to Consume
  std::optional<SignEvent> event;    // a verdict reached without a frame (route moved past the door)
};

class DoorSignCheck {
 public:
  explicit DoorSignCheck(const DoorSignCheckOptions& options = {});

  // Each loop step, with the route's goals and the current goal's index (GuidanceStep::goal_index).
  SignCheckStep Update(const PoseEstimate& pose, const std::vector<GuidanceGoal>& goals, int goal_index,
                       std::chrono::nanoseconds now);
  // The head frame asked for by the last Update, taken at `pose`. Returns the door's verdict when
  // this frame settles it. `intrinsics` must match the frame's size (checked: WF_DEMAND).
  std::optional<SignEvent> Consume(const cv::Mat& rgb, const sensors::CameraIntrinsics& intrinsics,
                                   const PoseEstimate& pose, std::chrono::nanoseconds now);
  // The same for a frame whose plates were read already (by the caller's DoorSignReader, shared with
  // the door-sign landmarks of localisation mode "full"); lines of text with no plate are skipped.
  std::optional<SignEvent> Consume(const std::vector<SignReading>& readings,
                                   const sensors::CameraIntrinsics& intrinsics, const PoseEstimate& pose,
                                   std::chrono::nanoseconds now);

  int frames() const { return frames_; }            // head frames consumed
  int signs_read() const { return signs_read_; }    // plates read near the door, over all frames
  int doors_met() const { return static_cast<int>(doors_.size()); }  // door goals met so far
  int doors_checked() const { return doors_checked_; }  // doors with a verdict
  int doors_matched() const { return doors_matched_; }  // ... that read the expected room
  // Milliseconds spent in DoorSignReader::Read, over all frames.
  double read_ms() const { return read_ms_; }
  // The plates read in the last frame consumed, with their estimated distance from the door (those
  // beyond max_sign_from_door_m did not count), for the log.
  struct PlateSeen {
    SignReading reading;
    double from_door_m = 0.0;
    double height_m = 0.0;  // estimated height of its centre above the floor
  };
  const std::vector<PlateSeen>& last_plates() const { return last_plates_; }

 private:
  struct Door {
    std::string room;
    Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
    std::optional<Eigen::Vector2d> into_m;  // unit normal of the door's wall, from the corridor in
    int frames = 0;
    std::vector<std::string> other_texts;
    bool done = false;
  };
  std::optional<SignEvent> Settle(Door& door);

  DoorSignCheckOptions options_;
  std::unique_ptr<DoorSignReader> reader_;  // created on the first frame
  std::vector<Door> doors_;  // every door goal met so far
  int current_ = -1;         // index into doors_ of the door being checked, -1 when none
  std::optional<std::chrono::nanoseconds> last_ask_;
  PoseEstimate last_ask_pose_;
  int frames_ = 0, signs_read_ = 0, doors_checked_ = 0, doors_matched_ = 0;
  double read_ms_ = 0.0;
  std::vector<PlateSeen> last_plates_;
};

// The room a door goal names: "606" for "door of 606" and "in front of the door of 606"; empty for
// other goals.
std::string DoorGoalRoom(const std::string& what);

}  // namespace navstack
