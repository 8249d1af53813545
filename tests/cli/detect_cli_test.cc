// `wayfinder detect signs`: plates in one image as JSON (text, confidence, box_px), on images made
// here (sign textures pasted on a wall at known places); bad input is one line naming the file, exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.h"
#include "worlds/sign_texture.h"

namespace {

// A light wall (B, G, R) with the sign `text` in `style` pasted `height_px` tall at `at`.
void Paste(cv::Mat& bgr, const std::string& text, const worlds::SignTextureOptions& style, cv::Point at,
           int height_px) {
  cv::Mat scaled;
  cv::resize(worlds::RenderSignTexture(text, style), scaled, {height_px * 3 / 2, height_px}, 0, 0, cv::INTER_AREA);
  scaled.copyTo(bgr(cv::Rect(at, scaled.size())));
}

TEST(DetectSignsCli, PrintsThePlatesReadWithTheirBoxes) {
  const std::filesystem::path dir = wftest::FreshTempDir("detect_signs");
  cv::Mat wall(600, 800, CV_8UC3, cv::Scalar(182, 190, 196));
  Paste(wall, "605", {}, {120, 200}, 80);  // the house style: 120 x 80 px
  worlds::SignTextureOptions navy;          // white on navy, no border
  navy.plate_bgr = {110, 50, 20};
  navy.text_bgr = {245, 245, 245};
  navy.shape = worlds::PlateShape::kPlain;
  Paste(wall, "B12", navy, {500, 300}, 60);
  const std::string image = (dir / "door.png").string(), json = (dir / "signs.json").string();
  ASSERT_TRUE(cv::imwrite(image, wall));
  const wftest::CommandResult r = wftest::RunWayfinder({"detect", "signs", "--rgb", image, "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["image"], image);
  EXPECT_EQ(j["width"], 800);
  ASSERT_EQ(j["signs"].size(), 2u) << r.out;
  // Largest first; each box the plate's inside, within a border's width of where it was pasted.
  EXPECT_EQ(j["signs"][0]["text"], "605");
  EXPECT_GE(j["signs"][0]["confidence"].get<double>(), 80.0);
  const std::vector<int> box = j["signs"][0]["box_px"];
  EXPECT_NEAR(box[0], 120, 5);
  EXPECT_NEAR(box[1], 200, 5);
  EXPECT_NEAR(box[2], 120, 8);
  EXPECT_NEAR(box[3], 80, 8);
  EXPECT_EQ(j["signs"][1]["text"], "B12");
  const std::vector<int> box2 = j["signs"][1]["box_px"];
  EXPECT_NEAR(box2[0], 500, 5);
  EXPECT_NEAR(box2[1], 300, 5);
  // --json writes what is printed.
  EXPECT_EQ(wftest::ReadFile(json), r.out);
}

TEST(DetectSignsCli, APhoneSizedJpegIsReadAtFullSize) {
  // A 3200 x 2400 photo, JPEG at quality 80: a wooden door with a white-on-black plate on it, 280 px
  // tall. The plate is found on the photo scaled down to 1280 px, and its box is in the photo's pixels.
  const std::filesystem::path dir = wftest::FreshTempDir("detect_signs_photo");
  cv::Mat photo(2400, 3200, CV_8UC3, cv::Scalar(170, 180, 188));
  cv::rectangle(photo, {1000, 300}, {1900, 2399}, cv::Scalar(40, 75, 120), cv::FILLED);  // the door
  cv::Mat grain(photo.size(), CV_8UC3);
  cv::RNG(3).fill(grain, cv::RNG::NORMAL, 0, 6);
  photo += grain;
  worlds::SignTextureOptions black;
  black.plate_bgr = {25, 25, 25};
  black.text_bgr = {240, 240, 240};
  black.shape = worlds::PlateShape::kRounded;
  black.surround_bgr = {40, 75, 120};
  Paste(photo, "214", black, {1240, 900}, 280);
  const std::string image = (dir / "door.jpg").string();
  ASSERT_TRUE(cv::imwrite(image, photo, {cv::IMWRITE_JPEG_QUALITY, 80}));
  const wftest::CommandResult r = wftest::RunWayfinder({"detect", "signs", "--rgb", image});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 3200);
  ASSERT_EQ(j["signs"].size(), 1u) << r.out;
  EXPECT_EQ(j["signs"][0]["text"], "214");
  const std::vector<int> box = j["signs"][0]["box_px"];
  // Within a few working pixels (2.5 photo pixels each) of the 420 x 280 plate.
  EXPECT_NEAR(box[0], 1240, 15);
  EXPECT_NEAR(box[1], 900, 15);
  EXPECT_NEAR(box[2], 420, 30);
  EXPECT_NEAR(box[3], 280, 30);
}

TEST(DetectSignsCli, AWallWithoutSignsListsNone) {
  const std::filesystem::path dir = wftest::FreshTempDir("detect_signs_none");
  cv::Mat wall(480, 640, CV_8UC3, cv::Scalar(182, 190, 196));
  cv::rectangle(wall, {400, 60}, {520, 470}, cv::Scalar(40, 50, 60), 8);  // a door frame
  const std::string image = (dir / "wall.jpg").string();
  ASSERT_TRUE(cv::imwrite(image, wall));
  const wftest::CommandResult r = wftest::RunWayfinder({"detect", "signs", "--rgb", image});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["signs"].empty()) << r.out;
}

TEST(DetectSignsCli, BadInputIsOneLineNamingTheFile) {
  const std::filesystem::path dir = wftest::FreshTempDir("detect_signs_bad");
  const std::string missing = (dir / "missing.png").string(), text = (dir / "notes.png").string(),
                    tiny = (dir / "tiny.png").string();
  std::ofstream(text) << "not an image\n";
  ASSERT_TRUE(cv::imwrite(tiny, cv::Mat(16, 40, CV_8UC3, cv::Scalar::all(200))));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {missing, "no such image file"}, {text, "not a readable image"}, {tiny, "40x16 px: too small"}};
  for (const auto& [file, expected] : cases) {
    const wftest::CommandResult r = wftest::RunWayfinder({"detect", "signs", "--rgb", file});
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("wayfinder: " + file + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const wftest::CommandResult r = wftest::RunWayfinder({"detect", "signs"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--rgb is required"), std::string::npos) << r.err;
}

}  // namespace
