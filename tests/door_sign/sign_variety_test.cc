// The door-sign reader's read rate on the variety of worlds::VariedSignStyle: N seeded sign plates
// (fonts, colours light-on-dark and dark-on-light, plate shapes, glare, blur) pasted on seeded walls,
// seen frontally and in perspective from 15-40 degrees off their face. The rates are printed (with a
// split by shape and polarity) and held to floors below what was measured (see the test's numbers).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navstack/door_sign.h"
#include "worlds/sign_texture.h"

namespace {

constexpr double kDeg = M_PI / 180.0;

struct Sample {
  cv::Mat rgb;
  std::string text;
  worlds::SignTextureOptions style;
  double yaw_deg = 0;
};

// Sample `i`: a room label, a varied style, a wall, a plate 36-90 px tall, frontal or seen from
// `max_yaw_deg` / 2.7 to `max_yaw_deg` to either side (and up to 8 degrees of pitch), with sensor noise.
Sample MakeSample(int i, double max_yaw_deg) {
  std::mt19937 rng(1000 + i);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * (rng() / 4294967296.0); };
  Sample s;
  const double kind = uniform(0, 1);
  const int number = 100 + static_cast<int>(rng() % 900);
  if (kind < 0.7) {
    s.text = std::to_string(number);
  } else if (kind < 0.85) {
    s.text = std::to_string(1000 + static_cast<int>(rng() % 9000));
  } else {
    s.text = std::string(1, static_cast<char>('A' + rng() % 6)) + std::to_string(number);
  }
  s.style = worlds::VariedSignStyle(static_cast<std::uint32_t>(i));
  const cv::Mat bgr = worlds::RenderSignTexture(s.text, s.style);
  cv::Mat tex;
  cv::cvtColor(bgr, tex, cv::COLOR_BGR2RGB);

  // The wall: light to mid, slightly tinted, speckled.
  const double wall = uniform(110, 225);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(wall, wall - uniform(0, 14), wall - uniform(0, 24)));
  // The plate in camera space: 0.30 x 0.20 m, turned by yaw about its vertical axis and pitch about
  // its horizontal one, at a distance that makes it `h_px` tall in a 600 px focal length camera.
  const double h_px = uniform(36, 90);
  if (max_yaw_deg > 0) {
    s.yaw_deg = uniform(max_yaw_deg / 2.7, max_yaw_deg) * (rng() % 2 ? 1 : -1);
  }
  const double pitch = max_yaw_deg > 0 ? uniform(-8, 8) * kDeg : 0.0;
  const double f = 600.0, z = f * 0.20 / h_px;
  const double cx = uniform(150, 490), cy = uniform(120, 360);
  const double yaw = s.yaw_deg * kDeg;
  std::array<cv::Point2f, 4> src = {cv::Point2f(0, 0), cv::Point2f(tex.cols - 1.f, 0),
                                    cv::Point2f(tex.cols - 1.f, tex.rows - 1.f), cv::Point2f(0, tex.rows - 1.f)};
  std::array<cv::Point2f, 4> dst;
  const double hw = 0.15, hh = 0.10;
  const double corners[4][2] = {{-hw, -hh}, {hw, -hh}, {hw, hh}, {-hw, hh}};
  for (int k = 0; k < 4; ++k) {
    const double x0 = corners[k][0], y0 = corners[k][1];
    // Yaw about the plate's vertical axis, then pitch about its horizontal one.
    double x = x0 * std::cos(yaw), zz = x0 * std::sin(yaw), y = y0;
    const double y1 = y * std::cos(pitch) - zz * std::sin(pitch), z1 = y * std::sin(pitch) + zz * std::cos(pitch);
    y = y1;
    zz = z1;
    dst[k] = cv::Point2f(static_cast<float>(cx + f * x / (z + zz)), static_cast<float>(cy + f * y / (z + zz)));
  }
  const cv::Mat H = cv::getPerspectiveTransform(src.data(), dst.data());
  cv::Mat warped, mask(tex.size(), CV_8UC1, cv::Scalar(255)), warped_mask;
  cv::warpPerspective(tex, warped, H, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpPerspective(mask, warped_mask, H, img.size(), cv::INTER_LINEAR);
  // Blend by the warped mask, so the plate's edge is anti-aliased as a camera sees it.
  cv::Mat img_f, warped_f, alpha;
  img.convertTo(img_f, CV_32FC3);
  warped.convertTo(warped_f, CV_32FC3);
  cv::cvtColor(warped_mask, alpha, cv::COLOR_GRAY2RGB);
  alpha.convertTo(alpha, CV_32FC3, 1.0 / 255);
  img_f = img_f.mul(cv::Scalar::all(1.0) - alpha) + warped_f.mul(alpha);
  cv::Mat noise(img.size(), CV_32FC3);
  cv::RNG cv_rng(rng());
  cv_rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  img_f += noise;
  img_f.convertTo(s.rgb, CV_8UC3);
  return s;
}

struct Tally {
  int tried = 0, read = 0, wrong = 0;
  double Rate() const { return tried ? static_cast<double>(read) / tried : 0.0; }
};

class SignVariety : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { reader_ = new navstack::DoorSignReader(); }
  static void TearDownTestSuite() { delete reader_; }

  // Reads `n` samples; prints the rate overall, by shape and by polarity, and each failure.
  Tally Measure(int n, double max_yaw_deg) {
    Tally all;
    std::map<std::string, Tally> by;
    const char* dir = std::getenv("WF_SIGN_VARIETY_DIR");
    for (int i = 0; i < n; ++i) {
      const Sample s = MakeSample(i, max_yaw_deg);
      std::vector<navstack::SignReading> low;
      const std::vector<navstack::SignReading> r = reader_->Read(s.rgb, &low);
      bool read = false, wrong = false;
      std::string texts, rejected;
      for (const navstack::SignReading& x : low) {
        rejected += x.text + "(" + std::to_string(static_cast<int>(x.confidence)) + ") ";
      }
      for (const navstack::SignReading& x : r) {
        texts += x.text + " ";
        (x.text == s.text ? read : wrong) = true;
      }
      const cv::Scalar& p = s.style.plate_bgr;
      const std::string polarity = p[0] + p[1] + p[2] > 3 * 128 ? "dark-on-light" : "light-on-dark";
      for (Tally* t : {&all, &by[worlds::PlateShapeName(s.style.shape)], &by[polarity],
                       &by[s.style.glare_strength > 0 ? "glare" : "no glare"],
                       &by[s.style.blur_fraction > 0 ? "blur" : "no blur"]}) {
        ++t->tried;
        t->read += read;
        t->wrong += wrong && !read;
      }
      if (!read) {
        std::printf("  not read: #%d \"%s\" %s %s yaw %.0f font %s: read \"%s\", below the floor \"%s\"\n", i,
                    s.text.c_str(), worlds::PlateShapeName(s.style.shape), polarity.c_str(), s.yaw_deg,
                    s.style.font_file.substr(s.style.font_file.rfind('/') + 1).c_str(), texts.c_str(),
                    rejected.c_str());
      }
      if (dir) {
        cv::Mat bgr;
        cv::cvtColor(s.rgb, bgr, cv::COLOR_RGB2BGR);
        cv::imwrite(std::string(dir) + "/" + std::to_string(i) + (max_yaw_deg > 0 ? "_oblique" : "_frontal") + ".png", bgr);
      }
    }
    std::printf("%s (%d samples): read %.1f %%, wrong text %d\n", max_yaw_deg > 0 ? "oblique 15-40 deg" : "frontal",
                all.tried, 100 * all.Rate(), all.wrong);
    for (const auto& [k, t] : by) std::printf("  %-14s %3d / %3d  %5.1f %%\n", k.c_str(), t.read, t.tried, 100 * t.Rate());
    return all;
  }
  static navstack::DoorSignReader* reader_;
};
navstack::DoorSignReader* SignVariety::reader_ = nullptr;

TEST(VariedSignStyle, IsDeterministicPerSeedAndVaried) {
  const cv::Mat a = worlds::RenderSignTexture("605", worlds::VariedSignStyle(7));
  const cv::Mat b = worlds::RenderSignTexture("605", worlds::VariedSignStyle(7));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  std::map<std::string, int> fonts, shapes;
  int dark_plates = 0, glare = 0, blur = 0;
  for (std::uint32_t seed = 0; seed < 200; ++seed) {
    const worlds::SignTextureOptions o = worlds::VariedSignStyle(seed);
    ++fonts[o.font_file];
    ++shapes[worlds::PlateShapeName(o.shape)];
    const cv::Scalar& p = o.plate_bgr;
    dark_plates += p[0] + p[1] + p[2] < 3 * 128;
    glare += o.glare_strength > 0;
    blur += o.blur_fraction > 0;
    EXPECT_NO_THROW(o.Validate()) << seed;
  }
  EXPECT_EQ(fonts.size(), worlds::SignFonts().size());
  EXPECT_EQ(shapes.size(), 4u);
  // Half light-on-dark, 40 % glare, half blurred: within 4 standard deviations over 200 draws.
  EXPECT_NEAR(dark_plates, 100, 28);
  EXPECT_NEAR(glare, 80, 28);
  EXPECT_NEAR(blur, 100, 28);
  // The default options are still the house style: a dark ring, a light plate.
  const cv::Mat house = worlds::RenderSignTexture("605");
  EXPECT_LT(house.at<cv::Vec3b>(1, 150)[0], 60);
  EXPECT_GT(house.at<cv::Vec3b>(20, 20)[0], 220);
}

// Measured (tesseract 5.3, December 2026): frontal 99 of 100, oblique 97 of 100, no confident wrong
// text. The misses are light text on dark inset or framed plates read below the confidence floor
// (see the printout). The floors leave five to seven samples for another tesseract's model; a
// confident wrong reading is what misleads a walker, so those are held to two.
TEST_F(SignVariety, ReadRateFrontal) {
  const Tally t = Measure(100, 0.0);
  EXPECT_GE(t.Rate(), 0.93);
  EXPECT_LE(t.wrong, 2);
}

TEST_F(SignVariety, ReadRateObliqueUpTo40Degrees) {
  const Tally t = Measure(100, 40.0);
  EXPECT_GE(t.Rate(), 0.90);
  EXPECT_LE(t.wrong, 2);
}

}  // namespace
