// Plan parsing, schema and routing: a plan drawn here with known truth, the real Mini-corridor plan,
// a hand-built schema with a known route, and strict schema loading.
#include <gtest/gtest.h>

#include <opencv2/freetype.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "navstack/plan_parser.h"
#include "navstack/route.h"
#include "tests/support/test_support.h"

namespace {

using navstack::NodeKind;

// A corridor (y 300..420) with three rooms above it; each room's door is a gap in the corridor wall
// with a quarter-circle swing inside the room (hinge at the gap's left end). The swing closes the room:
// a leak of even one pixel between arc and wall merges room and corridor (a known weakness).
struct DrawnPlan {
  cv::Mat image;
  std::vector<std::string> labels = {"1013", "1014", "1015"};
  std::vector<cv::Point> doors;  // gap centres
};

DrawnPlan DrawPlan() {
  DrawnPlan p;
  p.image = cv::Mat(600, 1000, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar k(0, 0, 0);
  cv::rectangle(p.image, {50, 50}, {950, 420}, k, 4);
  cv::line(p.image, {50, 300}, {950, 300}, k, 4);
  for (int i = 1; i < 3; ++i) cv::line(p.image, {50 + 300 * i, 50}, {50 + 300 * i, 300}, k, 4);
  auto ft = cv::freetype::createFreeType2();
  ft->loadFontData("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", 0);
  for (int i = 0; i < 3; ++i) {
    const int x0 = 50 + 300 * i;
    ft->putText(p.image, p.labels[i], {x0 + 100, 160}, 36, k, -1, cv::LINE_AA, false);
    const int g0 = x0 + 180, g1 = x0 + 240;  // the door gap in the corridor wall
    cv::rectangle(p.image, {g0 + 1, 297}, {g1 - 2, 303}, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::line(p.image, {g0, 300}, {g0, 300 - (g1 - g0)}, k, 2);                        // leaf
    cv::ellipse(p.image, {g0, 300}, {g1 - g0, g1 - g0}, 0, -90, 0, k, 2);             // swing
    p.doors.push_back({(g0 + g1) / 2, 300});
  }
  return p;
}

TEST(PlanParse, DrawnPlanRoomsReadAndDoorsAssociated) {
  const DrawnPlan p = DrawPlan();
  navstack::PlanParser parser;
  const navstack::PlanParse parse = parser.Parse(p.image);
  ASSERT_EQ(parse.schema.rooms().size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const navstack::SchemaRoom* r = parse.schema.FindRoom(p.labels[i]);
    ASSERT_NE(r, nullptr) << p.labels[i];
    ASSERT_TRUE(r->door_px.has_value()) << p.labels[i];
    EXPECT_NEAR(r->door_px->x(), p.doors[i].x, 8.0) << p.labels[i];
    EXPECT_NEAR(r->door_px->y(), p.doors[i].y, 6.0) << p.labels[i];
    ASSERT_TRUE(r->entry_px.has_value());
    EXPECT_GT(r->entry_px->y(), 302.0);  // the anchor is on the corridor side
    EXPECT_LT(r->entry_px->y(), 420.0);
  }
  // 1013 -> 1015 runs along the corridor past 1014's door.
  const navstack::Route route = navstack::PlanRoute(parse.schema, "1013", "1015");
  ASSERT_TRUE(route.ok()) << route.message;
  ASSERT_FALSE(route.landmarks.empty());
  EXPECT_EQ(route.landmarks.front().label, "1014");
  EXPECT_NEAR(route.length_px, 600 + 2 * 140, 120);
}

TEST(PlanParse, ImageWithoutTextGivesNoRoomsAndEmptyImageThrows) {
  navstack::PlanParser parser;
  cv::Mat blank(300, 400, CV_8UC1, cv::Scalar(255));
  cv::rectangle(blank, {20, 20}, {380, 280}, cv::Scalar(0), 3);
  EXPECT_TRUE(parser.Parse(blank).schema.rooms().empty());
  EXPECT_THROW(parser.Parse(cv::Mat()), wf::InputError);
  EXPECT_THROW(parser.Parse(cv::Mat(10, 10, CV_32FC1)), wf::InputError);
}

TEST(PlanParse, RealMiniCorridorRoomNumbersFound) {
  WF_REQUIRE_SHARED_DATA("floorplans_cmuq");
  const cv::Mat image = cv::imread((wftest::SharedDataDir() / "floorplans_cmuq/Mini-corridor-labelled.png").string(),
                                   cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  navstack::PlanParser parser;
  const navstack::PlanParse parse = parser.Parse(image);
  // The rooms of Mini-corridor.json, 1013 included (printed touching a thin line).
  for (const char* label : {"1001", "1004", "1005", "1006", "1013", "1014", "1015", "1016", "1017"}) {
    EXPECT_NE(parse.schema.FindRoom(label), nullptr) << label;
  }
  for (const auto& r : parse.schema.rooms()) EXPECT_EQ(r.label.size(), 4u) << r.label;
}

TEST(PlanParse, RealCsCorridorHairlineNumbersFound) {
  WF_REQUIRE_SHARED_DATA("floorplans_cmuq");
  const cv::Mat image = cv::imread((wftest::SharedDataDir() / "floorplans_cmuq/CS-corridor-labelled.png").string(),
                                   cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  navstack::PlanParser parser;
  const navstack::PlanParse parse = parser.Parse(image);
  // Printed in a hairline font whose 2, 3 and 8 break apart under Canny (these were all missed once),
  // and 1013 read as 1015 beside a thin wall line.
  for (const char* label : {"1013", "1018", "1020", "1021", "1022", "1023", "1024"}) {
    EXPECT_NE(parse.schema.FindRoom(label), nullptr) << label;
  }
  // Fewer false candidate regions make OCR cheaper: hatching and window mullions are no text.
  EXPECT_LT(parse.candidate_regions, 55);
}

// room A --door-- h1 --- h2 (corner) --- h3 --door-- room B; a landmark hangs off h2, and the doors
// of C (2 m down the corridor) and D (facing A's) off h1.
navstack::Schema HandSchema() {
  navstack::Schema::Parts p;
  p.image_width = 100;
  p.image_height = 100;
  p.scale_m_per_px = 0.1;
  p.rooms = {{"A", {0, 0}, Eigen::Vector2d(0, 10), Eigen::Vector2d(0, 20)},
             {"B", {60, 50}, Eigen::Vector2d(50, 50), Eigen::Vector2d(40, 50)},
             {"C", {-20, 40}, Eigen::Vector2d(-10, 40), Eigen::Vector2d(0, 40)},
             {"D", {-20, 20}, Eigen::Vector2d(-10, 20), Eigen::Vector2d(0, 20)}};
  const std::vector<std::tuple<NodeKind, std::string, Eigen::Vector2d>> n = {
      {NodeKind::kRoom, "A", {0, 0}},      {NodeKind::kDoor, "A", {0, 10}},  {NodeKind::kHallway, "A", {0, 20}},
      {NodeKind::kHallway, "", {0, 50}},   {NodeKind::kHallway, "B", {40, 50}}, {NodeKind::kDoor, "B", {50, 50}},
      {NodeKind::kRoom, "B", {60, 50}},    {NodeKind::kLandmark, "EXIT", {-5, 55}},
      {NodeKind::kDoor, "C", {-10, 40}},   {NodeKind::kRoom, "C", {-20, 40}},
      {NodeKind::kDoor, "D", {-10, 20}},   {NodeKind::kRoom, "D", {-20, 20}}};
  for (size_t i = 0; i < n.size(); ++i) {
    p.nodes.push_back({static_cast<int>(i), std::get<0>(n[i]), std::get<1>(n[i]), std::get<2>(n[i])});
  }
  p.edges = {{0, 1, 10}, {1, 2, 10}, {2, 3, 30}, {3, 4, 40},   {4, 5, 10},   {5, 6, 10},
             {3, 7, 7},  {2, 8, 22.4}, {8, 9, 10}, {2, 10, 10}, {10, 11, 10}};
  return navstack::Schema::Build(p);
}

TEST(Route, HandSchemaGivesKnownGoalsLandmarksAndDistances) {
  const navstack::Schema s = HandSchema();
  const navstack::Route r = navstack::PlanRoute(s, "A", "B");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.node_path, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_DOUBLE_EQ(r.length_px, 110);
  EXPECT_NEAR(*r.Metres(r.length_px), 11.0, 1e-9);
  ASSERT_EQ(r.goals.size(), 4u);  // leave A, turn at h2, door of B, arrive
  EXPECT_EQ(r.goals[0].what, "leave A through its door");
  EXPECT_EQ(r.goals[1].what, "turn left");  // heading down the image (+v), then +u: a left turn
  EXPECT_DOUBLE_EQ(r.goals[1].leg_px, 40);
  EXPECT_EQ(r.goals[3].what, "arrive at B");
  // Passed where they lie along the corridor; D's door faces A's, where the walker starts: not passed.
  ASSERT_EQ(r.landmarks.size(), 2u);
  EXPECT_EQ(r.landmarks[0].label, "C");  // C's door, 2 m down the corridor
  EXPECT_DOUBLE_EQ(r.landmarks[0].along_px, 40);
  EXPECT_EQ(r.landmarks[1].label, "EXIT");
  EXPECT_DOUBLE_EQ(r.landmarks[1].along_px, 50);
  EXPECT_NE(navstack::FormatRoute(r).find("11.0 m"), std::string::npos);
}

TEST(Route, FromAPointStartsAtTheNearestHallwayWayPoint) {
  const navstack::Schema s = HandSchema();
  // Standing in the corridor near h2 (0, 50), closer to room B's door than A's: no "leave A".
  const navstack::Route r = navstack::PlanRouteFromPoint(s, {3, 46}, "B");
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.node_path, (std::vector<int>{3, 4, 5, 6}));
  EXPECT_DOUBLE_EQ(r.length_px, 60);
  ASSERT_EQ(r.goals.size(), 2u);  // door of B, arrive
  EXPECT_EQ(r.goals[0].what, "door of B");
  EXPECT_EQ(r.goals[1].what, "arrive at B");
  EXPECT_EQ(navstack::PlanRouteFromPoint(s, {3, 46}, "Q").status, navstack::RouteStatus::kUnknownTo);
  // The CLI takes the point as --from-px.
  const auto dir = wftest::FreshTempDir("route_from_px");
  navstack::WriteSchema(dir / "s.json", s);
  const auto cli = wftest::RunWayfinder({"plan", "route", (dir / "s.json").string(), "--from-px", "3,46", "--to", "B"});
  EXPECT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_NE(cli.out.find("1. door of B in 5.0 m"), std::string::npos) << cli.out;
  EXPECT_EQ(wftest::RunWayfinder({"plan", "route", (dir / "s.json").string(), "--to", "B"}).exit_code, 2);
}

TEST(Route, UnknownLabelsAndDisconnectedRoomsAreTypedResults) {
  const navstack::Schema s = HandSchema();
  const navstack::Route r = navstack::PlanRoute(s, "Q", "B");
  EXPECT_EQ(r.status, navstack::RouteStatus::kUnknownFrom);
  EXPECT_NE(r.message.find("closest known"), std::string::npos);
  EXPECT_EQ(navstack::PlanRoute(s, "A", "exit").status, navstack::RouteStatus::kOk);  // landmark, any case
  navstack::Schema::Parts p;
  p.image_width = p.image_height = 10;
  p.nodes = {{0, NodeKind::kRoom, "X", {0, 0}}, {1, NodeKind::kRoom, "Y", {5, 5}}};
  EXPECT_EQ(navstack::PlanRoute(navstack::Schema::Build(p), "X", "Y").status, navstack::RouteStatus::kNoRoute);
}

TEST(Schema, JsonRoundTripAndStrictLoading) {
  const navstack::Schema s = HandSchema();
  const navstack::Schema back = navstack::SchemaFromJson(navstack::SchemaToJson(s), "mem");
  EXPECT_EQ(back.nodes().size(), s.nodes().size());
  EXPECT_EQ(back.edges().size(), s.edges().size());
  EXPECT_EQ(back.FindRoom("B")->door_px->x(), 50);
  auto message = [](const std::string& json) {
    try {
      navstack::SchemaFromJson(json, "s.json");
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string j = navstack::SchemaToJson(s);
  EXPECT_NE(message(j.substr(0, j.size() / 2)).find("s.json: not valid JSON"), std::string::npos);
  std::string typo = j;
  typo.replace(typo.find("\"rooms\""), 7, "\"roomz\"");
  EXPECT_NE(message(typo).find("roomz: unknown key"), std::string::npos);
  std::string bad_edge = j;
  bad_edge.replace(bad_edge.find("\"edges\": ["), 10, "\"edges\": [[0, 99, 1.0],");
  EXPECT_NE(message(bad_edge).find("graph.edges[0]"), std::string::npos);
}

TEST(Schema, NamesOfReadText) {
  EXPECT_EQ(navstack::RoomLabel("1O13"), "1013");
  EXPECT_EQ(navstack::RoomLabel("hall"), "");
  EXPECT_EQ(navstack::LandmarkKind("Hallway"), "HALLWAY");
  EXPECT_EQ(navstack::LandmarkKind("ELEVAT0R"), "ELEVATOR");
  EXPECT_EQ(navstack::LandmarkKind("MAN"), "");
}

}  // namespace
