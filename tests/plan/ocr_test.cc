// TextReader on TrueType-rendered labels: the exact text comes back, in the fonts plans use, thin and
// bold; a blank crop reads as nothing; the reader keeps tesseract's OpenMP on the calling thread.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "navstack/ocr.h"

namespace {

const std::string kFontDir = "/usr/share/fonts/truetype/dejavu/";

// Black text, cap height about `height_px`, on white with a margin, as the plan parser hands crops over.
cv::Mat RenderLine(const std::string& text, const std::string& font, int height_px) {
  auto ft = cv::freetype::createFreeType2();
  ft->loadFontData(kFontDir + font, 0);
  int baseline = 0;
  const cv::Size size = ft->getTextSize(text, height_px, -1, &baseline);
  const int margin = 16 + height_px / 3;
  cv::Mat bgr(size.height + 2 * margin, size.width + 2 * margin, CV_8UC3, cv::Scalar::all(255));
  ft->putText(bgr, text, {margin, margin + size.height}, height_px, cv::Scalar::all(0), -1, cv::LINE_AA, true);
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

TEST(TextReader, ReadsRenderedLabelsExactly) {
  if (!std::filesystem::exists(kFontDir + "DejaVuSans.ttf")) GTEST_SKIP() << "fonts-dejavu-core absent";
  navstack::TextReader reader;
  const std::vector<std::string> labels = {"1013", "2154", "B204", "6017A", "EXIT", "ELEVATOR", "STAIRS", "WOMEN"};
  for (const std::string font : {"DejaVuSans.ttf", "DejaVuSans-Bold.ttf", "DejaVuSansCondensed.ttf"}) {
    for (const std::string& label : labels) {
      for (const int height_px : {30, 40}) {
        const navstack::OcrResult r = reader.ReadLine(RenderLine(label, font, height_px));
        EXPECT_EQ(r.text, label) << font << " at " << height_px << " px";
      }
    }
  }
}

TEST(TextReader, SameCropSameReading) {
  if (!std::filesystem::exists(kFontDir + "DejaVuSans.ttf")) GTEST_SKIP() << "fonts-dejavu-core absent";
  navstack::TextReader reader;
  const cv::Mat crop = RenderLine("1021", "DejaVuSans.ttf", 40);
  const navstack::OcrResult a = reader.ReadLine(crop);
  reader.ReadLine(RenderLine("STAIRS", "DejaVuSans.ttf", 40));
  const navstack::OcrResult b = reader.ReadLine(crop);
  EXPECT_EQ(a.text, "1021");
  EXPECT_EQ(b.text, a.text);
  EXPECT_FLOAT_EQ(b.confidence, a.confidence);
}

TEST(TextReader, BlankCropReadsNothing) {
  navstack::TextReader reader;
  const navstack::OcrResult r = reader.ReadLine(cv::Mat(80, 200, CV_8UC1, cv::Scalar(255)));
  EXPECT_EQ(r.text, "");
}

TEST(TextReader, SingleThreadKeepsOpenMpOnTheCaller) {
  using GetLevels = int (*)();
  navstack::OcrOptions options;
  options.single_thread = true;
  navstack::TextReader reader(options);
  auto* get = reinterpret_cast<GetLevels>(dlsym(RTLD_DEFAULT, "omp_get_max_active_levels"));
  if (get == nullptr) GTEST_SKIP() << "tesseract built without OpenMP";
  EXPECT_EQ(get(), 0);
}

TEST(TextReader, MissingLanguageIsAnInputError) {
  navstack::OcrOptions options;
  options.language = "xx_no_such_language";
  EXPECT_THROW(navstack::TextReader reader(options), wf::InputError);
}

}  // namespace
