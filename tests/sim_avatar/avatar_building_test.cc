// The avatar in generated buildings: guided by the nearest-motor policy from its true pose, it walks
// from a corridor through a door to a point inside a room, without collision.
//
// Four generated floors (double, L, T, loop), three rooms each, two starts per room (standing at the
// anchor; walking from a corridor point 3 m before the anchor's foot) = 24 routes. Environment for
// longer runs: WF_DOOR_SEEDS=N walks every route with N seeds in the default-user test (2 by
// default); WF_DOOR_TRACE_DIR=dir writes a plan crop with the trace of every failed walk.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <numbers>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/sim_avatar/door_walks.h"
#include "worlds/plan_generator.h"
#include "tests/sim_avatar/guided_walk.h"
#include "tests/support/test_support.h"

namespace sim_test {
namespace {

struct Outcome {
  bool ok = false;
  std::string why;
};

Outcome Judge(const DoorRoute& route, const GuidedRun& run) {
  Outcome o;
  if (!run.collisions.empty()) {
    o.why = "hit " + run.collisions.front().geom;
  } else if (!run.stopped) {
    o.why = "did not stop at the goal";
  } else if ((run.final_position_m - route.points_m.back()).norm() > 0.5) {
    o.why = "stopped 0.5 m or more from the target";
  } else if (!InsideWithClearance(route.room_polygon_m, run.final_position_m, 0.25)) {
    o.why = "not inside the room";
  } else {
    o.ok = true;
  }
  return o;
}

GuideOptions DoorGuide(const DoorRoute& route) {
  GuideOptions g;  // the tuned defaults: stops ahead of the reaction time, caution at the door
  g.door_point = route.door_point;
  return g;
}

belt_model::UserProfile StandingUser(const DoorRoute& route) {
  belt_model::UserProfile p;  // defaults: 10 degree localisation error, 0.4 s latency, 1.2 m/s
  p.starts_walking = !route.from_anchor;  // at the anchor the person stands and waits for a cue
  return p;
}

class GeneratedBuildings : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::filesystem::path dir = wftest::FreshTempDir("avatar_buildings");
    const std::pair<unsigned, const char*> plans[] = {{11, "double"}, {12, "L"}, {13, "T"}, {14, "loop"}};
    for (const auto& [seed, layout] : plans) {
      buildings_.push_back(MakeGeneratedBuilding(seed, layout, dir / layout, 3));
    }
  }
  static void TearDownTestSuite() { buildings_.clear(); }
  static std::vector<GeneratedBuilding> buildings_;
};
std::vector<GeneratedBuilding> GeneratedBuildings::buildings_;

TEST_F(GeneratedBuildings, RoutesGoThroughRealDoors) {
  int routes = 0;
  for (const GeneratedBuilding& b : buildings_) {
    EXPECT_GE(b.routes.size(), 4u) << b.truth.layout;
    for (const DoorRoute& r : b.routes) {
      ++routes;
      EXPECT_GE(r.door_width_m, 0.85) << r.room;
      EXPECT_NEAR((r.points_m[r.door_point] - r.points_m[r.door_point - 1]).norm(), 0.7, 1e-6);
    }
  }
  EXPECT_GE(routes, 24);
}

TEST_F(GeneratedBuildings, DefaultUserWalksThroughDoorsIntoRooms) {
  int ok = 0, total = 0;
  for (const GeneratedBuilding& b : buildings_) {
    for (size_t i = 0; i < b.routes.size(); ++i) {
      const DoorRoute& r = b.routes[i];
      const uint32_t seeds = std::getenv("WF_DOOR_SEEDS") ? std::atoi(std::getenv("WF_DOOR_SEEDS")) : 2;
      for (uint32_t seed = 1; seed <= seeds; ++seed) {
        const GuidedRun run = WalkRoute(*b.model, r.points_m, r.start_heading_rad, StandingUser(r),
                                        seed + 100 * static_cast<uint32_t>(i), DoorGuide(r));
        const Outcome o = Judge(r, run);
        ++total;
        ok += o.ok;
        if (!o.ok) {
          if (const char* dir = std::getenv("WF_DOOR_TRACE_DIR")) {
            worlds::PlanGeneratorOptions po;
            po.seed = b.truth.seed;
            po.layout = b.truth.layout;
            po.rooms = 10;
            cv::Mat img = worlds::GeneratePlan(po).clean.clone();
            auto px = [&](const Eigen::Vector2d& w) {
              const Eigen::Vector2d q = b.truth.WorldToPixel(w);
              return cv::Point(int(std::lround(q.x())), int(std::lround(q.y())));
            };
            for (size_t k = 0; k + 1 < r.points_m.size(); ++k)
              cv::line(img, px(r.points_m[k]), px(r.points_m[k + 1]), {0, 200, 0}, 1);
            for (const auto& q : run.trace_m) cv::circle(img, px(q), 1, {0, 0, 255}, -1);
            const cv::Point c = px(r.points_m[r.door_point]);
            cv::Rect roi(c.x - 80, c.y - 80, 160, 160);
            roi &= cv::Rect(0, 0, img.cols, img.rows);
            cv::Mat crop;
            cv::resize(img(roi), crop, {}, 4, 4, cv::INTER_NEAREST);
            cv::imwrite(std::string(dir) + "/" + b.truth.layout + "_" + r.room + (r.from_anchor ? "a" : "c") +
                            std::to_string(seed) + ".png", crop);
          }
          std::cout << b.truth.layout << " room " << r.room << (r.from_anchor ? " (anchor)" : " (corridor)")
                    << " seed " << seed << ": " << o.why << " end " << run.final_position_m.transpose()
                    << " target " << r.points_m.back().transpose() << "\n";
        }
      }
    }
  }
  std::cout << "default user: " << ok << " / " << total << " door walks succeeded\n";
  // 2 seeds x 24 routes here: 47 / 48; over 20 seeds (WF_DOOR_SEEDS=20) 94-95 % (see the report).
  EXPECT_GE(ok, 0.9 * total);
}

TEST_F(GeneratedBuildings, AWellLocalisingUserWalksEveryRouteWithoutCollision) {
  // 3 degree localisation error, otherwise the default user: every route, no collision, inside.
  // (Over 4 seeds per route 95 of 96 succeed; the one failure is a door right after a corner.)
  for (const GeneratedBuilding& b : buildings_) {
    for (const DoorRoute& r : b.routes) {
      belt_model::UserProfile user = StandingUser(r);
      user.single_motor_sigma_deg = 3.0;
      const GuidedRun run = WalkRoute(*b.model, r.points_m, r.start_heading_rad, user, 1, DoorGuide(r));
      const Outcome o = Judge(r, run);
      EXPECT_TRUE(o.ok) << b.truth.layout << " room " << r.room
                        << (r.from_anchor ? " from its anchor: " : " from the corridor: ") << o.why;
      EXPECT_TRUE(run.collisions.empty());
    }
  }
}

}  // namespace
}  // namespace sim_test
