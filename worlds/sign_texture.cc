#include "worlds/sign_texture.h"

#include <filesystem>

#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace worlds {

void SignTextureOptions::Validate() const {
  if (width_px < 16 || width_px > 4096) {
    throw wf::InputError("sign.width_px = " + std::to_string(width_px) + ": must be in [16, 4096]");
  }
  if (height_px < 16 || height_px > 4096) {
    throw wf::InputError("sign.height_px = " + std::to_string(height_px) +
                         ": must be in [16, 4096]");
  }
  if (!(text_height_fraction > 0.0 && text_height_fraction < 1.0)) {
    throw wf::InputError("sign.text_height_fraction = " + std::to_string(text_height_fraction) +
                         ": must be in (0, 1)");
  }
  if (!std::filesystem::is_regular_file(font_file)) {
    throw wf::InputError("sign.font_file = " + font_file + ": font not found (install fonts-dejavu-core)");
  }
}

cv::Mat RenderSignTexture(const std::string& text, const SignTextureOptions& options) {
  options.Validate();
  if (text.empty()) throw wf::InputError("sign text is empty");
  cv::Mat plate(options.height_px, options.width_px, CV_8UC3, cv::Scalar(235, 240, 242));
  const int border = std::max(2, options.height_px / 25);
  cv::rectangle(plate, {0, 0}, {options.width_px - 1, options.height_px - 1}, cv::Scalar(40, 40, 40),
                border);
  cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
  ft->loadFontData(options.font_file, 0);
  int height = static_cast<int>(options.height_px * options.text_height_fraction);
  int baseline = 0;
  cv::Size size = ft->getTextSize(text, height, -1, &baseline);
  // Shrink long labels until they fit with a margin.
  const int max_width = options.width_px - 6 * border;
  if (size.width > max_width) {
    height = height * max_width / size.width;
    size = ft->getTextSize(text, height, -1, &baseline);
  }
  const cv::Point origin((options.width_px - size.width) / 2, (options.height_px + size.height) / 2);
  ft->putText(plate, text, origin, height, cv::Scalar(20, 20, 20), -1, cv::LINE_AA, true);
  return plate;
}

}  // namespace worlds
