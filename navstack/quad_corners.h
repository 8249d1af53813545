// Corner order of a four-cornered outline found in an image (a photographed plan sheet, a sign plate),
// as cv::getPerspectiveTransform wants it.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace navstack {

// The four points of `quad` (exactly 4; image pixels, y down) as top-left (smallest x + y),
// top-right (largest x - y), bottom-right (largest x + y), bottom-left (smallest x - y).
std::array<cv::Point2f, 4> OrderQuadCorners(const std::vector<cv::Point>& quad);

}  // namespace navstack
