// Sign plates as textures: TrueType text on a plate, the way door signs look, so that OCR can read
// them in rendered frames.
//
// The default options draw the house style (black DejaVu Sans Bold on a light plate with a dark
// border). `VariedSignStyle(seed)` draws the variety of real buildings, deterministically per seed:
// several fonts (DejaVu, Liberation: fonts-dejavu-core, fonts-dejavu-extra, fonts-liberation2),
// dark text on light plates and light text on dark ones, plate shapes (framed, plain, rounded, an
// inset line), a glare spot and blur. Oblique views are not drawn: they come from where the camera
// stands (or, in tests, from a perspective warp of the texture).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace worlds {

enum class PlateShape {
  kFramed,   // a dark (or light) border ring at the plate's edge
  kPlain,    // the plate's colour only, no border
  kRounded,  // rounded corners, no ring; outside the corners is `surround_bgr`
  kInset,    // a thin line inset from the edge, the plate's colour outside it
};
const char* PlateShapeName(PlateShape shape);  // "framed", "plain", "rounded", "inset"

struct SignTextureOptions {
  int width_px = 300;   // [16, 4096]
  int height_px = 200;  // [16, 4096]
  // A TrueType font file; DejaVu Sans Bold is what Debian's fonts-dejavu-core installs.
  std::string font_file = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";
  double text_height_fraction = 0.55;  // cap height of the text relative to the plate, (0, 1)
  // Colours, B, G, R.
  cv::Scalar plate_bgr{235, 240, 242};
  cv::Scalar text_bgr{20, 20, 20};
  cv::Scalar border_bgr{40, 40, 40};      // the ring (kFramed) or the inset line (kInset)
  cv::Scalar surround_bgr{182, 190, 196};  // outside a rounded plate's corners (a wall's colour)
  PlateShape shape = PlateShape::kFramed;
  double border_fraction = 0.04;         // ring or line width per plate height, [0, 0.2]
  double corner_radius_fraction = 0.15;  // kRounded: corner radius per plate height, [0, 0.5]
  // A glare spot: the plate brightened toward white, `glare_strength` at the centre (0 = none),
  // falling off as a Gaussian of `glare_radius_fraction` of the plate height.
  double glare_strength = 0.0;           // [0, 1]
  double glare_x_fraction = 0.5, glare_y_fraction = 0.5;  // centre across / down the plate, [0, 1]
  double glare_radius_fraction = 0.25;   // (0, 2]
  double blur_fraction = 0.0;            // Gaussian blur sigma per plate height, [0, 0.1]
  void Validate() const;                 // throws wf::InputError naming the field (sign.*)
};

// The fonts VariedSignStyle draws from (all installed by scripts/setup.sh).
const std::vector<std::string>& SignFonts();

// A sign style drawn from `seed` (the same seed, the same style), at the default plate size: one of
// SignFonts(), text 40-62 % of the plate height; dark-on-light or light-on-dark (half each); a shape
// (framed 40 %, plain 20 %, rounded 20 %, inset 20 %); a glare spot on 40 % (strength 0.3-0.75);
// blur on half (sigma 0.3-1.5 % of the plate height).
SignTextureOptions VariedSignStyle(std::uint32_t seed);

// Returns CV_8UC3 (B, G, R) with `text` centred. Throws wf::InputError for bad options, an empty text
// or a font that cannot be loaded.
cv::Mat RenderSignTexture(const std::string& text, const SignTextureOptions& options = {});

}  // namespace worlds
