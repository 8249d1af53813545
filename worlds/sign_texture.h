// Sign plates as textures: black TrueType text on a light plate with a dark border, the way door
// signs look, so that OCR can read them in rendered frames.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace worlds {

struct SignTextureOptions {
  int width_px = 300;
  int height_px = 200;
  // A TrueType font file; DejaVu Sans Bold is what Debian's fonts-dejavu-core installs.
  std::string font_file = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";
  double text_height_fraction = 0.55;  // cap height of the text relative to the plate, (0, 1)
  void Validate() const;
};

// Returns CV_8UC3 (B, G, R) with `text` centred. Throws wf::InputError for bad options, an empty text
// or a font that cannot be loaded.
cv::Mat RenderSignTexture(const std::string& text, const SignTextureOptions& options = {});

}  // namespace worlds
