#include "worlds/sign_texture.h"

#include <cmath>
#include <filesystem>
#include <random>

#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace worlds {
namespace {

void RequireIn(double v, double lo, double hi, const std::string& field) {
  if (!(v >= lo && v <= hi)) {
    throw wf::InputError("sign." + field + " = " + std::to_string(v) + ": must be in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
  }
}

// Uniform draws from the raw 32-bit outputs of mt19937, whose sequence the standard fixes (the
// distributions' algorithms it does not): the same seed gives the same style with any library.
class Draw {
 public:
  explicit Draw(std::uint32_t seed) : rng_(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * (rng_() / 4294967296.0); }
  int Index(int n) { return static_cast<int>(rng_() % static_cast<std::uint32_t>(n)); }
  bool Chance(double p) { return Uniform(0, 1) < p; }

 private:
  std::mt19937 rng_;
};

// Plate and text colours (B, G, R) of real door signs.
struct Scheme {
  cv::Scalar plate, text;
};
const Scheme kDarkOnLight[] = {
    {{235, 240, 242}, {20, 20, 20}},    // white, black
    {{200, 230, 240}, {40, 30, 20}},    // cream, dark brown
    {{205, 205, 200}, {30, 30, 30}},    // light grey, black
    {{120, 215, 245}, {25, 25, 25}},    // yellow, black
    {{245, 245, 245}, {110, 50, 20}},   // white, dark blue
    {{190, 200, 170}, {35, 40, 20}},    // pale green-grey, dark green
};
const Scheme kLightOnDark[] = {
    {{110, 50, 20}, {245, 245, 245}},   // navy, white
    {{30, 30, 30}, {240, 240, 240}},    // black, white
    {{40, 80, 30}, {230, 240, 240}},    // dark green, white
    {{40, 30, 110}, {235, 240, 245}},   // maroon, white
    {{40, 60, 90}, {190, 225, 240}},    // brown, cream
    {{80, 75, 70}, {235, 235, 235}},    // slate grey, white
    {{150, 90, 30}, {250, 250, 250}},   // mid blue, white
};

}  // namespace

const char* PlateShapeName(PlateShape shape) {
  switch (shape) {
    case PlateShape::kFramed: return "framed";
    case PlateShape::kPlain: return "plain";
    case PlateShape::kRounded: return "rounded";
    case PlateShape::kInset: return "inset";
  }
  return "?";
}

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
  RequireIn(border_fraction, 0.0, 0.2, "border_fraction");
  RequireIn(corner_radius_fraction, 0.0, 0.5, "corner_radius_fraction");
  RequireIn(glare_strength, 0.0, 1.0, "glare_strength");
  RequireIn(glare_x_fraction, 0.0, 1.0, "glare_x_fraction");
  RequireIn(glare_y_fraction, 0.0, 1.0, "glare_y_fraction");
  RequireIn(glare_radius_fraction, 1e-3, 2.0, "glare_radius_fraction");
  RequireIn(blur_fraction, 0.0, 0.1, "blur_fraction");
  if (!std::filesystem::is_regular_file(font_file)) {
    throw wf::InputError("sign.font_file = " + font_file +
                         ": font not found (install fonts-dejavu-core fonts-dejavu-extra fonts-liberation2)");
  }
}

const std::vector<std::string>& SignFonts() {
  static const std::vector<std::string> fonts = {
      "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
      "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
      "/usr/share/fonts/truetype/dejavu/DejaVuSerif-Bold.ttf",
      "/usr/share/fonts/truetype/dejavu/DejaVuSansMono-Bold.ttf",
      "/usr/share/fonts/truetype/dejavu/DejaVuSansCondensed-Bold.ttf",
      "/usr/share/fonts/truetype/liberation2/LiberationSans-Bold.ttf",
      "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
      "/usr/share/fonts/truetype/liberation2/LiberationSerif-Regular.ttf",
  };
  return fonts;
}

SignTextureOptions VariedSignStyle(std::uint32_t seed) {
  Draw d(seed);
  SignTextureOptions o;
  o.font_file = SignFonts()[d.Index(static_cast<int>(SignFonts().size()))];
  o.text_height_fraction = d.Uniform(0.40, 0.62);
  const bool light_on_dark = d.Chance(0.5);
  const Scheme& s = light_on_dark ? kLightOnDark[d.Index(std::size(kLightOnDark))]
                                  : kDarkOnLight[d.Index(std::size(kDarkOnLight))];
  o.plate_bgr = s.plate;
  o.text_bgr = s.text;
  // A ring or line in the text's colour (the usual), or darker than a light plate's text.
  o.border_bgr = s.text;
  const double shape = d.Uniform(0, 1);
  o.shape = shape < 0.4 ? PlateShape::kFramed : shape < 0.6 ? PlateShape::kPlain
          : shape < 0.8 ? PlateShape::kRounded : PlateShape::kInset;
  o.border_fraction = o.shape == PlateShape::kInset ? d.Uniform(0.012, 0.025) : d.Uniform(0.025, 0.06);
  o.corner_radius_fraction = d.Uniform(0.08, 0.3);
  const double wall = d.Uniform(150, 215);
  o.surround_bgr = cv::Scalar(wall - 10, wall - 4, wall);
  if (d.Chance(0.4)) {
    o.glare_strength = d.Uniform(0.3, 0.75);
    o.glare_x_fraction = d.Uniform(0.1, 0.9);
    o.glare_y_fraction = d.Uniform(0.1, 0.9);
    o.glare_radius_fraction = d.Uniform(0.12, 0.4);
  }
  if (d.Chance(0.5)) o.blur_fraction = d.Uniform(0.003, 0.015);
  return o;
}

cv::Mat RenderSignTexture(const std::string& text, const SignTextureOptions& options) {
  options.Validate();
  if (text.empty()) throw wf::InputError("sign text is empty");
  const int w = options.width_px, h = options.height_px;
  // The house style's ring is max(2, h / 25): kept to the pixel for the default options.
  const int border = std::max(2, static_cast<int>(std::floor(h * options.border_fraction + 1e-9)));
  cv::Mat plate(h, w, CV_8UC3, options.plate_bgr);
  switch (options.shape) {
    case PlateShape::kFramed:
      if (options.border_fraction > 0) cv::rectangle(plate, {0, 0}, {w - 1, h - 1}, options.border_bgr, border);
      break;
    case PlateShape::kPlain: break;
    case PlateShape::kRounded: {
      plate.setTo(options.surround_bgr);
      const int r = static_cast<int>(std::lround(options.corner_radius_fraction * h));
      cv::rectangle(plate, {r, 0}, {w - 1 - r, h - 1}, options.plate_bgr, cv::FILLED);
      cv::rectangle(plate, {0, r}, {w - 1, h - 1 - r}, options.plate_bgr, cv::FILLED);
      for (const cv::Point c : {cv::Point(r, r), cv::Point(w - 1 - r, r), cv::Point(r, h - 1 - r),
                                cv::Point(w - 1 - r, h - 1 - r)}) {
        cv::circle(plate, c, r, options.plate_bgr, cv::FILLED, cv::LINE_AA);
      }
      break;
    }
    case PlateShape::kInset: {
      const int inset = std::max(3, h / 14);
      const int line = std::max(1, static_cast<int>(std::lround(options.border_fraction * h)));
      cv::rectangle(plate, {inset, inset}, {w - 1 - inset, h - 1 - inset}, options.border_bgr, line, cv::LINE_AA);
      break;
    }
  }
  cv::Ptr<cv::freetype::FreeType2> ft = cv::freetype::createFreeType2();
  ft->loadFontData(options.font_file, 0);
  int height = static_cast<int>(h * options.text_height_fraction);
  int baseline = 0;
  cv::Size size = ft->getTextSize(text, height, -1, &baseline);
  // Shrink long labels until they fit with a margin (inside an inset line, too).
  const int margin = options.shape == PlateShape::kInset ? std::max(3, h / 14) + border : 0;
  const int max_width = w - 6 * std::max(2, h / 25) - 2 * margin;
  if (size.width > max_width) {
    height = height * max_width / size.width;
    size = ft->getTextSize(text, height, -1, &baseline);
  }
  const cv::Point origin((w - size.width) / 2, (h + size.height) / 2);
  ft->putText(plate, text, origin, height, options.text_bgr, -1, cv::LINE_AA, true);
  if (options.glare_strength > 0) {
    const double cx = options.glare_x_fraction * (w - 1), cy = options.glare_y_fraction * (h - 1);
    const double s2 = 2.0 * std::pow(options.glare_radius_fraction * h, 2);
    for (int y = 0; y < h; ++y) {
      auto* row = plate.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        const double g = options.glare_strength * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / s2);
        for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<uchar>(row[x][c] + g * (255 - row[x][c]));
      }
    }
  }
  if (options.blur_fraction > 0) cv::GaussianBlur(plate, plate, {0, 0}, options.blur_fraction * h);
  return plate;
}

}  // namespace worlds
