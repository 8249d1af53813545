// Thinning of a free-space mask and its simplification into a graph (internal to plan parsing, public
// for tests).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace navstack {

// Zhang-Suen thinning. `mask`: CV_8UC1, non-zero = foreground. Returns a CV_8UC1 0/1 skeleton.
cv::Mat ThinZhangSuen(const cv::Mat& mask);

struct SkeletonGraph {
  std::vector<cv::Point2d> nodes;        // skeleton pixels
  std::vector<int> key_of_node;          // index into `keys` for nodes that are keys, else -1
  struct Edge { int a, b; double length; };
  std::vector<Edge> edges;
};

// Simplifies a 0/1 skeleton into nodes at junctions, end points, corners (Douglas-Peucker with
// `corner_tolerance_px`) and at the given key pixels (snapped to the nearest skeleton pixel; -1 in
// `snapped` when the skeleton is empty). Spurs shorter than `min_spur_px` ending away from keys are
// dropped. Lengths are in skeleton pixels.
SkeletonGraph SkeletonToGraph(const cv::Mat& skeleton, const std::vector<cv::Point2d>& keys,
                              double corner_tolerance_px, double min_spur_px, std::vector<int>* snapped);

}  // namespace navstack
