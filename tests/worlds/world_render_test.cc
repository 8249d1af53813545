// Rendered views of a built world: a door sign seen from 2 m in front shows its label texture.
#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"
#include "tests/support/test_support.h"
#include "tests/worlds/corridor_truth.h"
#include "tests/worlds/world_probe.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/plan_generator.h"
#include "worlds/sign_texture.h"

namespace {

// Normalised cross-correlation of two equally sized grey images.
double Ncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat fa, fb;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  fa -= cv::mean(fa)[0];
  fb -= cv::mean(fb)[0];
  return fa.dot(fb) / std::sqrt(fa.dot(fa) * fb.dot(fb) + 1e-12);
}

// Renders every door sign of `b` (world at `world_xml`) from 2 m in front and compares the plate's
// image with its label texture. Returns the number of signs checked. Where the corridor in front is
// narrower than 2.15 m the view is from 0.15 m before the opposite wall (counted in `closer`).
int CheckSignsFromTwoMetres(const worlds::BuildingModel& b, const std::filesystem::path& world_xml,
                            const std::filesystem::path& snapshot, int* closer) {
  sim::MjModelPtr m = sim::LoadModelFromFile(world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  sim::RenderOptions ro;
  ro.width = 640;
  ro.height = 480;
  ro.shadows = false;
  auto renderer = sim::RgbdRenderer::Create(*m, ro);
  const double fovy = 45.0 * M_PI / 180.0;
  int checked = 0;
  *closer = 0;
  for (const worlds::SignPlate& plate : b.signs()) {
    if (plate.kind != "door") continue;
    const Eigen::Vector3d facing(plate.facing.x(), plate.facing.y(), 0);
    const double free_m = wftest::Ray(*m, *d, plate.centre_m + 0.01 * facing, facing);
    double dist = 2.0;
    if (free_m >= 0 && free_m < dist + 0.15) {
      ++*closer;
      dist = free_m - 0.15;
      EXPECT_GT(dist, 1.0) << plate.text << ": corridor in front of the sign is " << free_m << " m wide";
    }
    const Eigen::Vector3d eye = plate.centre_m + dist * facing;
    const double yaw = std::atan2(-plate.facing.y(), -plate.facing.x());
    const sensors::RgbdFrame f = renderer->RenderPose(*d, sim::CameraPoseFromYawPitch(eye, yaw, 0.0), fovy);
    // Depth at the image centre is the distance to the plate's face.
    EXPECT_NEAR(f.depth_m.at<float>(240, 320), dist, 0.01) << plate.text;
    // The plate's projection: 0.30 x 0.20 m at dist.
    const auto k = f.intrinsics;
    const double w = k.fx * (plate.width_m / 2) / dist, h = k.fy * (plate.height_m / 2) / dist;
    const cv::Rect roi(static_cast<int>(k.cx - w * 0.9), static_cast<int>(k.cy - h * 0.9),
                       static_cast<int>(1.8 * w), static_cast<int>(1.8 * h));
    cv::Mat seen, expected;
    cv::cvtColor(f.rgb(roi), seen, cv::COLOR_RGB2GRAY);
    const cv::Mat tex = worlds::RenderSignTexture(plate.text);
    cv::Mat tex_roi = tex(cv::Rect(tex.cols / 20, tex.rows / 20, tex.cols * 18 / 20, tex.rows * 18 / 20));
    cv::cvtColor(tex_roi, expected, cv::COLOR_BGR2GRAY);
    cv::resize(expected, expected, seen.size(), 0, 0, cv::INTER_AREA);
    const double ncc = Ncc(seen, expected);
    EXPECT_GT(ncc, 0.6) << plate.text;
    // Another label does not match as well: the comparison can tell labels apart.
    cv::Mat other;
    cv::cvtColor(worlds::RenderSignTexture("11")(cv::Rect(tex.cols / 20, tex.rows / 20, tex.cols * 18 / 20,
                                                           tex.rows * 18 / 20)),
                 other, cv::COLOR_BGR2GRAY);
    cv::resize(other, other, seen.size(), 0, 0, cv::INTER_AREA);
    EXPECT_LT(Ncc(seen, other), ncc - 0.1) << plate.text;
    if (checked == 0) {
      cv::Mat bgr;
      cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
      cv::imwrite(snapshot.string(), bgr);
    }
    ++checked;
  }
  return checked;
}

TEST(WorldRender, SignFromTwoMetresShowsItsLabel) {
  const auto dir = wftest::FreshTempDir("sign_render");
  const worlds::BuildingModel b = worlds::BuildingModel::FromTruth(wftest::CorridorTruth());
  const worlds::MjcfSummary s = worlds::WriteMjcfWorld(b, dir);
  int closer = 0;
  EXPECT_EQ(CheckSignsFromTwoMetres(b, s.world_xml, dir / "sign_view.png", &closer), 6);
  EXPECT_EQ(closer, 0);
}

// The same on generated plans (their corridors are 1.8-3 m wide: some views are closer than 2 m).
TEST(WorldRender, GeneratedPlanSignsFromTwoMetresShowTheirLabels) {
  for (const auto& [seed, layout, style] : {std::tuple{1u, "double", "solid"}, std::tuple{8u, "loop", "double"}}) {
    worlds::PlanGeneratorOptions o;
    o.seed = seed;
    o.layout = layout;
    o.wall_style = style;
    o.rooms = 12;
    const auto dir = wftest::FreshTempDir(std::string("gen_sign_render_") + layout);
    const worlds::BuildingModel b = worlds::BuildingModel::FromTruth(worlds::GeneratePlan(o).truth);
    const worlds::MjcfSummary s = worlds::WriteMjcfWorld(b, dir);
    int closer = 0;
    EXPECT_EQ(CheckSignsFromTwoMetres(b, s.world_xml, dir / "sign_view.png", &closer), 12) << layout;
    std::printf("%s: %d of 12 signs seen from less than 2 m\n", layout, closer);
  }
}

}  // namespace
