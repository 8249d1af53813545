// DoorSignReader on synthetic head frames: sign textures (worlds::RenderSignTexture) pasted into a
// textured wall image at known places and sizes, straight and foreshortened; DoorSignCheck's policy
// on frames built to match the walker's pose (a plate of known size at a known place).
#include "navstack/door_sign.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "worlds/sign_texture.h"

namespace navstack {
namespace {

using std::chrono::milliseconds;
constexpr double kDeg = M_PI / 180.0;

// A light, speckled wall (RGB), seeded.
cv::Mat Wall(int width, int height, unsigned seed) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(196, 190, 182));
  cv::Mat noise(height, width, CV_8UC3);
  std::mt19937 rng(seed);
  cv::RNG cv_rng(rng());
  cv_rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  img += noise;
  return img;
}

// Pastes the sign `text` with its top-left corner at `at`, `height_px` tall (width keeps the texture's
// 3:2, or 9:4 when `wide`).
void Paste(cv::Mat& img, const std::string& text, cv::Point at, int height_px, bool wide = false) {
  worlds::SignTextureOptions o;
  if (wide) o.width_px = 450;
  cv::Mat bgr = worlds::RenderSignTexture(text, o), rgb, scaled;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::resize(rgb, scaled, {height_px * o.width_px / o.height_px, height_px}, 0, 0, cv::INTER_AREA);
  scaled.copyTo(img(cv::Rect(at, scaled.size())));
}

class DoorSignReaderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { reader_ = new DoorSignReader(); }
  static void TearDownTestSuite() { delete reader_; }
  static DoorSignReader* reader_;
};
DoorSignReader* DoorSignReaderTest::reader_ = nullptr;

TEST_F(DoorSignReaderTest, Reads606ExactlyWhereItWasPasted) {
  cv::Mat img = Wall(640, 480, 1);
  Paste(img, "606", {250, 180}, 60);  // 90 x 60 px
  const std::vector<SignReading> r = reader_->Read(img);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].text, "606");
  EXPECT_GT(r[0].confidence, 70.0f);
  // The box is the plate's inside: a border's width (2-3 px at this size) in from the pasted plate.
  EXPECT_NEAR(r[0].box_px.x, 250, 4);
  EXPECT_NEAR(r[0].box_px.y, 180, 4);
  EXPECT_NEAR(r[0].box_px.width, 90, 6);
  EXPECT_NEAR(r[0].box_px.height, 60, 6);
  EXPECT_NEAR(r[0].plate_height_px, 60, 6);
}

TEST_F(DoorSignReaderTest, ReadsPlatesFrom24To160PixelsTall) {
  for (int h : {24, 32, 48, 80, 160}) {
    cv::Mat img = Wall(640, 480, 2);
    Paste(img, "613", {100, 100}, h);
    const std::vector<SignReading> r = reader_->Read(img);
    ASSERT_EQ(r.size(), 1u) << h << " px";
    EXPECT_EQ(r[0].text, "613") << h << " px";
  }
}

TEST_F(DoorSignReaderTest, ReadsTwoPlatesLargestFirst) {
  cv::Mat img = Wall(640, 480, 3);
  Paste(img, "605", {40, 200}, 50);
  Paste(img, "EXIT", {330, 120}, 70, /*wide=*/true);
  const std::vector<SignReading> r = reader_->Read(img);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].text, "EXIT");
  EXPECT_NEAR(r[0].box_px.x, 330, 4);
  EXPECT_EQ(r[1].text, "605");
  EXPECT_NEAR(r[1].box_px.x, 40, 4);
}

TEST_F(DoorSignReaderTest, ReadsAForeshortenedPlate) {
  // The plate seen obliquely: its far edge 70% of its near edge's height, 45% of its width.
  cv::Mat img = Wall(640, 480, 4);
  worlds::SignTextureOptions o;
  cv::Mat bgr = worlds::RenderSignTexture("606", o), rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  const std::array<cv::Point2f, 4> src = {cv::Point2f(0, 0), cv::Point2f(299, 0), cv::Point2f(299, 199),
                                          cv::Point2f(0, 199)};
  const std::array<cv::Point2f, 4> dst = {cv::Point2f(300, 200), cv::Point2f(345, 212), cv::Point2f(345, 254),
                                          cv::Point2f(300, 270)};
  cv::Mat mask(200, 300, CV_8UC1, cv::Scalar(255)), warped, warped_mask;
  const cv::Mat H = cv::getPerspectiveTransform(src.data(), dst.data());
  cv::warpPerspective(rgb, warped, H, img.size(), cv::INTER_AREA);
  cv::warpPerspective(mask, warped_mask, H, img.size(), cv::INTER_NEAREST);
  warped.copyTo(img, warped_mask);
  const std::vector<SignReading> r = reader_->Read(img);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].text, "606");
  EXPECT_NEAR(r[0].plate_height_px, 0.5 * (70 + 42), 5);
}

TEST_F(DoorSignReaderTest, APlateAmongLargerPanelsIsReadFirst) {
  // Five framed panels larger than the plate (a door's, windows), each a four-cornered light region
  // in a dark ring as a plate is, and more than max_plates (4): the plate, which holds characters,
  // is read first all the same.
  cv::Mat img = Wall(640, 480, 8);
  for (int i = 0; i < 5; ++i) {
    const cv::Rect panel(20 + 120 * i, 20, 100, 150);
    img(panel).setTo(cv::Scalar(225, 225, 220));
    cv::rectangle(img, panel, cv::Scalar(50, 45, 40), 4);
  }
  Paste(img, "614", {300, 300}, 50);
  const std::vector<SignReading> r = reader_->Read(img);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].text, "614");
  EXPECT_NEAR(r[0].box_px.x, 300, 4);
}

TEST_F(DoorSignReaderTest, ReadsTheNumberOfATwoLinePlateAndLightTextOnDark) {
  cv::Mat img = Wall(640, 480, 9);
  // A plate of two lines in a dark ring: the number, and a word under it in smaller letters.
  worlds::SignTextureOptions line;
  line.shape = worlds::PlateShape::kPlain;
  cv::Mat number, word, two_lines, two_rgb;
  cv::resize(worlds::RenderSignTexture("512", line), number, {180, 80}, 0, 0, cv::INTER_AREA);
  cv::resize(worlds::RenderSignTexture("LAB", line), word, {180, 50}, 0, 0, cv::INTER_AREA);
  cv::vconcat(number, word, two_lines);
  cv::rectangle(two_lines, {0, 0}, {179, 129}, cv::Scalar(40, 40, 40), 4);
  cv::cvtColor(two_lines, two_rgb, cv::COLOR_BGR2RGB);
  two_rgb.copyTo(img(cv::Rect(60, 100, 180, 130)));
  // White on navy, no border.
  worlds::SignTextureOptions o;
  o.plate_bgr = {110, 50, 20};
  o.text_bgr = {245, 245, 245};
  o.shape = worlds::PlateShape::kPlain;
  cv::Mat bgr = worlds::RenderSignTexture("608", o), rgb, scaled;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::resize(rgb, scaled, {90, 60}, 0, 0, cv::INTER_AREA);
  scaled.copyTo(img(cv::Rect(400, 150, 90, 60)));
  std::vector<std::string> texts;
  for (const SignReading& x : reader_->Read(img)) texts.push_back(x.text);
  const std::string all = ::testing::PrintToString(texts);
  EXPECT_NE(std::find(texts.begin(), texts.end(), "512"), texts.end()) << all;
  EXPECT_NE(std::find(texts.begin(), texts.end(), "608"), texts.end()) << all;
  // Nothing read wrong: the plate's two lines read whole, or as its lines.
  for (const std::string& t : texts) EXPECT_TRUE(t == "512" || t == "LAB" || t == "512LAB" || t == "608") << all;
}

TEST_F(DoorSignReaderTest, APlateCutByTheImageEdgeIsNotRead) {
  // "605" with its last digit out of the frame would read "60".
  cv::Mat img = Wall(640, 480, 10);
  worlds::SignTextureOptions o;
  cv::Mat bgr = worlds::RenderSignTexture("605", o), rgb, scaled;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::resize(rgb, scaled, {120, 80}, 0, 0, cv::INTER_AREA);
  scaled(cv::Rect(0, 0, 80, 80)).copyTo(img(cv::Rect(560, 200, 80, 80)));
  for (const SignReading& x : reader_->Read(img)) ADD_FAILURE() << "read \"" << x.text << "\" at x " << x.box_px.x;
}

TEST_F(DoorSignReaderTest, AnImageWithoutASignReadsNothing) {
  cv::Mat img = Wall(640, 480, 5);
  // Things that are not signs: a dark door frame, an empty plate, a dark bar, a shadowed band.
  cv::rectangle(img, {400, 60}, {520, 470}, cv::Scalar(60, 50, 40), 8);
  cv::Mat empty(60, 90, CV_8UC3, cv::Scalar(242, 240, 235));
  cv::rectangle(empty, {0, 0}, {89, 59}, cv::Scalar(40, 40, 40), 3);
  empty.copyTo(img(cv::Rect(100, 100, 90, 60)));
  cv::rectangle(img, {50, 300}, {350, 320}, cv::Scalar(30, 30, 30), cv::FILLED);
  img(cv::Rect(0, 380, 640, 100)) *= 0.6;
  EXPECT_TRUE(reader_->Read(img).empty());
  EXPECT_TRUE(reader_->Read(Wall(320, 240, 6)).empty());
}

TEST(DoorSignReaderOptions, AreValidatedWithTheFieldName) {
  DoorSignReaderOptions o;
  o.read_height_px = 8;
  try {
    o.Validate();
    FAIL() << "no throw";
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("door_sign.reader.read_height_px"), std::string::npos) << e.what();
  }
  DoorSignCheckOptions c;
  c.max_frames_per_door = 0;
  EXPECT_THROW(c.Validate(), wf::InputError);
}

TEST(DoorGoalRoom, NamesTheRoomOfDoorGoalsOnly) {
  EXPECT_EQ(DoorGoalRoom("door of 606"), "606");
  EXPECT_EQ(DoorGoalRoom("in front of the door of 606"), "606");
  EXPECT_EQ(DoorGoalRoom("arrive at 606"), "");
  EXPECT_EQ(DoorGoalRoom("turn left"), "");
}

TEST(AnnounceSign, SaysWhatTheSignReads) {
  EXPECT_EQ(AnnounceSign(SignOutcome::kSignMatches, "606", "606").message, "Door sign reads 606");
  EXPECT_EQ(AnnounceSign(SignOutcome::kSignMismatch, "606", "605").message, "The sign here reads 605, not 606");
  EXPECT_EQ(AnnounceSign(SignOutcome::kSignUnreadable, "606", "").message, "I could not read the door sign");
  EXPECT_STREQ(SignOutcomeName(SignOutcome::kSignMismatch), "door_sign_mismatch");
}

// ---- The policy ----

// A corridor along +x; the door of 606 at (10, 1.3) in the wall y = 1.3, its approach goal 1.3 m in
// front of it, the room beyond.
std::vector<GuidanceGoal> Goals() {
  return {{{5.0, 0.0}, "turn left", 5.0},
          {{10.0, 0.0}, "in front of the door of 606", 10.0},
          {{10.0, 1.3}, "door of 606", 11.3},
          {{10.0, 4.0}, "arrive at 606", 14.0}};
}

PoseEstimate At(double x, double y, double heading_deg) {
  PoseEstimate p;
  p.position_m = {x, y};
  p.heading_rad = heading_deg * kDeg;
  p.valid = true;
  return p;
}

const sensors::CameraIntrinsics kHead = sensors::CameraIntrinsics::FromVerticalFov(640, 480, 43.0 * kDeg);

// The head frame of a walker at `pose` with the sign `text` (0.30 x 0.20 m) centred at `sign_m`, 1.5 m
// high (the camera at 1.6 m); a blank wall when `text` is empty.
cv::Mat HeadFrame(const PoseEstimate& pose, const std::string& text, const Eigen::Vector2d& sign_m) {
  cv::Mat img = Wall(kHead.width, kHead.height, 7);
  if (text.empty()) return img;
  const Eigen::Vector2d forward(std::cos(pose.heading_rad), std::sin(pose.heading_rad)), right(forward.y(), -forward.x());
  const Eigen::Vector2d d = sign_m - pose.position_m;
  const double z = d.dot(forward), x = d.dot(right);
  const int h = static_cast<int>(std::lround(kHead.fy * 0.20 / z));
  const int u = static_cast<int>(std::lround(kHead.cx + kHead.fx * x / z)), v = static_cast<int>(std::lround(kHead.cy + kHead.fy * 0.1 / z));
  Paste(img, text, {u - 3 * h / 4, v - h / 2}, h);
  return img;
}

TEST(DoorSignCheck, AsksOnlyNearADoorGoalAndSpeaksOnceWhenTheSignMatches) {
  DoorSignCheck check;
  const std::vector<GuidanceGoal> goals = Goals();
  milliseconds t{0};
  // Far from the door, and near it but on a goal that is not a door: no frame.
  EXPECT_FALSE(check.Update(At(2, 0, 0), goals, 0, t).wants_frame);
  EXPECT_FALSE(check.Update(At(9, 0, 0), goals, 0, t += milliseconds(100)).wants_frame);
  // On the approach goal, 4.2 m from the place east of the door: still too far.
  EXPECT_FALSE(check.Update(At(6.8, 0, 0), goals, 1, t += milliseconds(100)).wants_frame);
  // 3.2 m from it, that place 19 degrees to the left, seen 66 degrees from its face: a frame.
  EXPECT_TRUE(check.Update(At(7.8, 0, 5), goals, 1, t += milliseconds(100)).wants_frame);
  // Walking on along the corridor, 1.6 m from the door: the signs beside it are out of view.
  EXPECT_FALSE(check.Update(At(9.1, 0, 0), goals, 1, t += milliseconds(300)).wants_frame);
  EXPECT_FALSE(check.Update(At(9.6, 0, 0), goals, 1, t += milliseconds(300)).wants_frame);
  // At the approach goal, turning to the door: the place east of the door comes into view.
  EXPECT_TRUE(check.Update(At(10, 0, 40), goals, 1, t += milliseconds(300)).wants_frame);
  // Rate-limited: not again within 0.25 s ...
  EXPECT_FALSE(check.Update(At(10, 0, 45), goals, 1, t += milliseconds(100)).wants_frame);
  // ... and not facing away.
  EXPECT_FALSE(check.Update(At(10, 0, -90), goals, 1, t += milliseconds(300)).wants_frame);
  // Facing the door: a frame, which reads the door's own sign; spoken once.
  const PoseEstimate facing = At(10, 0, 80);
  ASSERT_TRUE(check.Update(facing, goals, 1, t += milliseconds(300)).wants_frame);
  const std::optional<SignEvent> e = check.Consume(HeadFrame(facing, "606", {10.72, 1.28}), kHead, facing, t);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->outcome, SignOutcome::kSignMatches);
  EXPECT_EQ(e->message, "Door sign reads 606");
  EXPECT_EQ(check.frames(), 1);
  EXPECT_EQ(check.signs_read(), 1);
  EXPECT_EQ(check.doors_matched(), 1);
  // The door is read: no more frames for it, on the approach goal or on the door goal itself, and
  // nothing said when the route moves on.
  for (int goal : {1, 2, 2, 3}) {
    const SignCheckStep s = check.Update(At(10, 0.5, 90), goals, goal, t += milliseconds(400));
    EXPECT_FALSE(s.wants_frame);
    EXPECT_FALSE(s.event.has_value());
  }
}

TEST(DoorSignCheck, WarnsWhenTheSignNamesAnotherRoom) {
  DoorSignCheckOptions o;
  o.max_frames_per_door = 3;
  DoorSignCheck check(o);
  const std::vector<GuidanceGoal> goals = Goals();
  milliseconds t{0};
  std::optional<SignEvent> e;
  // Turning to the door: three views, 12 degrees apart.
  for (int i = 0; i < 3; ++i) {
    const PoseEstimate facing = At(10, 0, 50 + 12 * i);
    ASSERT_TRUE(check.Update(facing, goals, 1, t += milliseconds(300)).wants_frame) << i;
    e = check.Consume(HeadFrame(facing, "605", {10.72, 1.28}), kHead, facing, t);
    if (i < 2) {
      EXPECT_FALSE(e.has_value()) << i;  // the frames are not spent yet
    }
  }
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->outcome, SignOutcome::kSignMismatch);
  EXPECT_EQ(e->read, "605");
  EXPECT_EQ(e->message, "The sign here reads 605, not 606");
  EXPECT_EQ(check.doors_checked(), 1);
  EXPECT_EQ(check.doors_matched(), 0);
  EXPECT_FALSE(check.Update(At(10, 0, 80), goals, 1, t += milliseconds(300)).wants_frame);
}

TEST(DoorSignCheck, ASignFarFromTheDoorIsAnotherDoorsAndABlankViewCannotBeRead) {
  DoorSignCheckOptions o;
  o.max_frames_per_door = 2;
  DoorSignCheck check(o);
  const std::vector<GuidanceGoal> goals = Goals();
  const PoseEstimate facing = At(10, 0, 60);
  milliseconds t{0};
  // A "605" sign 4 m down the corridor (the next door's), then a blank wall.
  ASSERT_TRUE(check.Update(facing, goals, 1, t += milliseconds(300)).wants_frame);
  EXPECT_FALSE(check.Consume(HeadFrame(facing, "605", {12.5, 4.0}), kHead, facing, t).has_value());
  EXPECT_EQ(check.signs_read(), 0);
  // Standing still and looking the same way: no new frame, however long.
  EXPECT_FALSE(check.Update(facing, goals, 1, t += milliseconds(2000)).wants_frame);
  const PoseEstimate turned = At(10, 0, 48);
  ASSERT_TRUE(check.Update(turned, goals, 1, t += milliseconds(300)).wants_frame);
  const std::optional<SignEvent> e = check.Consume(HeadFrame(turned, "", Eigen::Vector2d::Zero()), kHead, turned, t);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->outcome, SignOutcome::kSignUnreadable);
  EXPECT_EQ(e->message, "I could not read the door sign");
}

TEST(DoorSignCheck, OneMisreadingIsNotAWarningAndMovingOnSettlesTheDoor) {
  DoorSignCheck check;  // 6 frames a door, a wrong text must be read twice
  const std::vector<GuidanceGoal> goals = Goals();
  const PoseEstimate facing = At(10, 0, 75);
  milliseconds t{0};
  ASSERT_TRUE(check.Update(facing, goals, 1, t += milliseconds(300)).wants_frame);
  EXPECT_FALSE(check.Consume(HeadFrame(facing, "605", {10.72, 1.28}), kHead, facing, t).has_value());
  // The walker goes through the door before the frames are spent: the verdict comes with Update.
  const SignCheckStep s = check.Update(At(10, 3, 90), goals, 3, t += milliseconds(300));
  EXPECT_FALSE(s.wants_frame);
  ASSERT_TRUE(s.event.has_value());
  EXPECT_EQ(s.event->outcome, SignOutcome::kSignUnreadable);
  // A door never looked at (the walker did not face it) says nothing.
  DoorSignCheck quiet;
  EXPECT_FALSE(quiet.Update(At(10, 0, 180), goals, 1, t).wants_frame);
  EXPECT_FALSE(quiet.Update(At(10, 3, 90), goals, 3, t += milliseconds(300)).event.has_value());
  EXPECT_EQ(quiet.doors_checked(), 0);
}

}  // namespace
}  // namespace navstack
