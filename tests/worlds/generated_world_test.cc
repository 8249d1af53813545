// Worlds built from GENERATED plans (several seeds, all four layouts, both wall styles) against the
// truth they came from: mj_ray from the corridor centre-line graph hits walls where the truth's wall
// rectangles say, every door admits a 0.25 m capsule, no corridor point lies inside a wall geom, and
// every door carries its sign. The hand-made corridor of building_test.cc checks the same on a truth
// written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "sim/mujoco_model.h"
#include "tests/support/test_support.h"
#include "tests/worlds/world_probe.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/plan_generator.h"
#include "worlds/sign_texture.h"

namespace {

struct Case {
  unsigned seed;
  const char* layout;
  const char* style;
  int rooms;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.layout << "/" << c.style << " seed " << c.seed << ", " << c.rooms << " rooms";
}

std::string CaseName(const testing::TestParamInfo<Case>& info) {
  return std::string(info.param.layout) + "_" + info.param.style + "_seed" + std::to_string(info.param.seed);
}

// One generated plan and its built world, shared by the tests of a case.
struct GeneratedWorld {
  worlds::PlanTruth truth;
  std::filesystem::path dir;
  worlds::MjcfSummary summary;
  sim::MjModelPtr model;
  sim::MjDataPtr data;
};

const GeneratedWorld& World(const Case& c) {
  static std::map<std::string, std::unique_ptr<GeneratedWorld>> cache;
  const std::string key = std::string(c.layout) + c.style + std::to_string(c.seed);
  auto& slot = cache[key];
  if (!slot) {
    worlds::PlanGeneratorOptions o;
    o.seed = c.seed;
    o.layout = c.layout;
    o.wall_style = c.style;
    o.rooms = c.rooms;
    slot = std::make_unique<GeneratedWorld>();
    slot->truth = worlds::GeneratePlan(o).truth;
    slot->dir = wftest::FreshTempDir("gen_" + key);
    slot->summary = worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(slot->truth), slot->dir);
    slot->model = sim::LoadModelFromFile(slot->summary.world_xml);
    slot->data = sim::MakeData(*slot->model);
    mj_forward(slot->model.get(), slot->data.get());
  }
  return *slot;
}

// Points on the corridor centre-line graph: its nodes and points every `step_m` along its edges.
std::vector<Eigen::Vector2d> CentreLinePoints(const worlds::PlanTruth& t, double step_m) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& n : t.graph_nodes) out.push_back(t.PixelToWorld(n.px));
  for (const auto& e : t.graph_edges) {
    const Eigen::Vector2d a = t.PixelToWorld(t.graph_nodes.at(e.a).px), b = t.PixelToWorld(t.graph_nodes.at(e.b).px);
    const int n = static_cast<int>((b - a).norm() / step_m);
    for (int i = 1; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }
  return out;
}

class GeneratedWorldTest : public testing::TestWithParam<Case> {};

TEST_P(GeneratedWorldTest, RaysFromTheCentreLineHitWallsWhereTheTruthSays) {
  const GeneratedWorld& w = World(GetParam());
  mjData& d = *w.data;
  int tested = 0, skipped = 0, through_doors = 0;
  for (const Eigen::Vector2d& p : CentreLinePoints(w.truth, 0.5)) {
    for (int k = 0; k < 16; ++k) {
      const double a = k * M_PI / 8;
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      const double expected = wftest::TruthRay(w.truth, p, u);
      // Rays that graze a corner are ill-conditioned: 2 mm of wall more or less moves their hit by
      // more than the tolerance. They say nothing about the builder; skip them.
      const double near = wftest::TruthRay(w.truth, p, u, 0.002), far = wftest::TruthRay(w.truth, p, u, -0.002);
      if ((near < 0) != (far < 0) || std::abs(far - near) > 0.02) {
        ++skipped;
        continue;
      }
      const double got = wftest::Ray(*w.model, d, {p.x(), p.y(), 1.0}, {u.x(), u.y(), 0.0});
      if (expected < 0) {
        EXPECT_LT(got, 0) << "ray from " << p.transpose() << " at " << a << " rad leaves the building in the truth";
      } else {
        EXPECT_NEAR(got, expected, 0.02) << "ray from " << p.transpose() << " at " << a << " rad";
        // The same ray among visible geoms only (what a camera sees) ends at the same wall face.
        EXPECT_NEAR(wftest::Ray(*w.model, d, {p.x(), p.y(), 1.0}, {u.x(), u.y(), 0.0}, wftest::kVisibleGroups),
                    expected, 0.02)
            << "visible ray from " << p.transpose() << " at " << a << " rad";
      }
      ++tested;
      through_doors += expected > 4.0;
    }
  }
  EXPECT_GT(tested, 400);
  EXPECT_LT(skipped, tested / 10);
  EXPECT_GT(through_doors, 0);
}

TEST_P(GeneratedWorldTest, NoCorridorPointLiesInsideAWall) {
  const GeneratedWorld& w = World(GetParam());
  int checked = 0;
  for (const Eigen::Vector2d& p : CentreLinePoints(w.truth, 0.1)) {
    ASSERT_FALSE(wftest::InsideTruthWall(w.truth, p)) << "truth problem: centre-line point " << p.transpose()
                                                     << " lies in one of its own walls";
    for (double z : {0.1, 1.0, 2.0}) {
      EXPECT_FALSE(wftest::InsideAnyWall(*w.model, *w.data, {p.x(), p.y(), z})) << p.transpose() << " z " << z;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
  // The check can fail: the middle of a wall segment is inside a wall geom.
  const auto& seg = w.truth.walls.front();
  const Eigen::Vector2d mid = w.truth.PixelToWorld((seg.p0_px + seg.p1_px) / 2);
  EXPECT_TRUE(wftest::InsideAnyWall(*w.model, *w.data, {mid.x(), mid.y(), 1.0}));
}

TEST_P(GeneratedWorldTest, EveryDoorAdmitsAQuarterMetreCapsule) {
  const GeneratedWorld& w = World(GetParam());
  wftest::CapsuleProbe probe(w.summary.world_xml);
  int beside_blocked = 0;
  for (const worlds::Door& door : w.truth.doors) {
    const Eigen::Vector2d h = w.truth.PixelToWorld(door.hinge_px), l = w.truth.PixelToWorld(door.latch_px);
    const Eigen::Vector2d c = (h + l) / 2, out = w.truth.PixelToWorld(door.anchor_px);
    const Eigen::Vector2d in = c - (out - c);  // as far beyond the door as the anchor is before it
    EXPECT_EQ(probe.Hits(out, in), 0) << "door " << door.id << " (" << door.room << ") at " << c.transpose()
                                      << ", " << (l - h).norm() << " m wide";
    // A sweep one door width to the side runs into the wall the door is in.
    const Eigen::Vector2d side = (l - h).normalized() * ((l - h).norm() + 0.1);
    beside_blocked += probe.Hits(out + side, in + side) > 0;
  }
  EXPECT_GT(beside_blocked, static_cast<int>(w.truth.doors.size()) / 2);
}

TEST_P(GeneratedWorldTest, EachDoorHasASignWithItsLabelTexture) {
  const GeneratedWorld& w = World(GetParam());
  const mjModel& m = *w.model;
  int rooms = 0;
  for (const worlds::Door& door : w.truth.doors) {
    std::string label = door.room, body = "sign_" + door.room;
    if (label.empty()) {  // landmark doors carry the landmark's sign
      for (const worlds::Landmark& lm : w.truth.landmarks) {
        if (lm.door_id == door.id) label = lm.label.empty() ? lm.kind : lm.label;
      }
      if (label.empty()) continue;
      body = "landmark_" + label;
    }
    // Landmarks repeat (two EXITs): accept the numbered bodies too, and take the one at this door.
    const Eigen::Vector2d c =
        w.truth.PixelToWorld((door.hinge_px + door.latch_px) / 2), out = w.truth.PixelToWorld(door.anchor_px);
    int found = -1;
    for (int k = 1; k <= 4 && found < 0; ++k) {
      const std::string name = k == 1 ? body : body + "_" + std::to_string(k);
      const int id = mj_name2id(&m, mjOBJ_BODY, name.c_str());
      if (id < 0) break;
      const Eigen::Vector2d p(w.data->xpos[3 * id], w.data->xpos[3 * id + 1]);
      if ((p - c).norm() < 1.5) found = id;
    }
    ASSERT_GE(found, 0) << "no sign body " << body << " near door " << door.id << " at " << c.transpose();
    const Eigen::Vector3d p(w.data->xpos + 3 * found);
    // Beside the door, on the corridor side, at sign height.
    EXPECT_GT((p.head<2>() - c).dot((out - c).normalized()), 0.0) << body;
    EXPECT_GT(std::abs((p.head<2>() - c).dot((w.truth.PixelToWorld(door.latch_px) - c).normalized())),
              (door.width_px * w.truth.scale_m_per_px) / 2)
        << body << " covers the door opening";
    EXPECT_NEAR(p.z(), door.room.empty() ? 2.0 : 1.5, 1e-9) << body;
    const int mat = m.geom_matid[m.body_geomadr[found]];
    ASSERT_GE(mat, 0);
    const std::string material = mj_id2name(&m, mjOBJ_MATERIAL, mat);
    const cv::Mat tex = cv::imread((w.dir / (material + ".png")).string(), cv::IMREAD_COLOR);
    worlds::SignTextureOptions to;
    if (door.room.empty()) to.width_px = 450;
    const cv::Mat expected = worlds::RenderSignTexture(label, to);
    ASSERT_EQ(tex.size(), expected.size()) << material;
    EXPECT_EQ(cv::norm(tex, expected, cv::NORM_INF), 0.0) << material;
    rooms += !door.room.empty();
  }
  EXPECT_EQ(rooms, GetParam().rooms);
}

TEST_P(GeneratedWorldTest, SameSeedGivesByteIdenticalWorldXml) {
  const GeneratedWorld& w = World(GetParam());
  const auto dir = wftest::FreshTempDir("gen_again_" + CaseName({GetParam(), 0}));
  worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(w.truth), dir);
  for (const auto& entry : std::filesystem::directory_iterator(w.dir)) {
    EXPECT_EQ(wftest::ReadFile(entry.path()), wftest::ReadFile(dir / entry.path().filename()))
        << entry.path().filename();
  }
}

INSTANTIATE_TEST_SUITE_P(Plans, GeneratedWorldTest,
                         testing::Values(Case{1, "double", "solid", 12}, Case{2, "double", "double", 16},
                                         Case{3, "L", "solid", 14}, Case{4, "L", "double", 12},
                                         Case{5, "T", "solid", 12}, Case{6, "T", "double", 14},
                                         Case{7, "loop", "solid", 16}, Case{8, "loop", "double", 12}),
                         CaseName);

}  // namespace
