#include "navstack/quad_corners.h"

#include <algorithm>

#include "common/error.h"

namespace navstack {

std::array<cv::Point2f, 4> OrderQuadCorners(const std::vector<cv::Point>& quad) {
  WF_DEMAND(quad.size() == 4);
  auto by = [&](auto key, bool largest) {
    return cv::Point2f(*std::max_element(quad.begin(), quad.end(), [&](const cv::Point& a, const cv::Point& b) {
      return largest ? key(a) < key(b) : key(a) > key(b);
    }));
  };
  const auto sum = [](const cv::Point& p) { return p.x + p.y; };
  const auto diff = [](const cv::Point& p) { return p.x - p.y; };
  return {by(sum, false), by(diff, true), by(sum, true), by(diff, false)};
}

}  // namespace navstack
