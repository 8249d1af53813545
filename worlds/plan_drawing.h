// Internal to the floor-plan generator: rendering a layout the way posted plans are drawn, and the
// phone-photo snapshot of the result.
#pragma once

#include <random>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "worlds/plan_layout.h"
#include "worlds/plan_truth.h"

namespace worlds::plan_internal {

// Draws walls (truth.walls), doors, landmark symbols and all text onto a white CV_8UC3 image of the
// layout's size. Sets each truth room's label_px and appends truth.landmarks, both at the centre of the
// printed label's ink. Throws wf::EnvironmentError when the DejaVu fonts are missing.
cv::Mat DrawPlan(const Layout& layout, bool double_walls, int floor, std::mt19937& rng, PlanTruth& truth);

// A phone photo of the posted plan: poster frame, title and legend, small rotation and perspective,
// uneven lighting, blur, sensor noise, JPEG artefacts. *H_snapshot_plan maps clean pixels to the result's.
cv::Mat MakeSnapshot(const cv::Mat& clean, int floor, double scale_m_per_px, std::mt19937& rng,
                     Eigen::Matrix3d* H_snapshot_plan);

}  // namespace worlds::plan_internal
