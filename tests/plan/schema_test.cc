// The parsed-schema JSON reader on inputs the fuzzer (fuzz/schema_json) found.
#include "navstack/schema.h"

#include <gtest/gtest.h>

#include <exception>
#include <string>
#include <vector>

#include "common/error.h"

namespace {

const char kSchema[] = R"({
 "graph": {"edges": [[0, 1, 10.5]],
           "nodes": [{"id": 0, "kind": "room", "label": "A", "px": [0, 0]},
                     {"id": 1, "kind": "door", "label": "A", "px": [0, 10]}]},
 "image": {"height": 80, "width": 100},
 "landmarks": [],
 "rooms": [{"door_px": [0, 10], "entry_px": null, "label": "A", "label_px": [0, 0]}],
 "scale_m_per_px": SCALE
})";

std::string WithScale(const std::string& scale) {
  std::string s = kSchema;
  s.replace(s.find("SCALE"), 5, scale);
  return s;
}

std::string ErrorOf(const std::string& json) {
  try {
    navstack::SchemaFromJson(json, "s.json");
  } catch (const wf::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "no error";
}

TEST(SchemaJson, ReadsTheHandWrittenSchema) {
  const navstack::Schema s = navstack::SchemaFromJson(WithScale("0.05"), "s.json");
  EXPECT_EQ(s.image_width(), 100);
  EXPECT_DOUBLE_EQ(*s.scale_m_per_px(), 0.05);
  ASSERT_EQ(s.Neighbours(0).size(), 1u);
  EXPECT_DOUBLE_EQ(s.Neighbours(0)[0].second, 10.5);
}

// Found by fuzz/schema_json: a number too large for a double made nlohmann throw its out_of_range
// (406, "number overflow"), which escaped as a crash of the reader instead of wf::InputError.
TEST(SchemaJson, NumberOverflowIsBadJsonNamingTheFile) {
  const std::string e = ErrorOf(WithScale("1e999"));
  EXPECT_EQ(e.rfind("s.json: not valid JSON (", 0), 0u) << e;
  EXPECT_NE(e.find("number overflow parsing '1e999'"), std::string::npos) << e;
}

// Found by fuzz/schema_json: integers beyond int were wrapped, so "width": 4294967397 read as 101
// and a node id of 4294967296 as 0.
TEST(SchemaJson, IntegersBeyondIntAreRefusedNotWrapped) {
  std::string wide = WithScale("null");
  wide.replace(wide.find("\"width\": 100"), 12, "\"width\": 4294967397");
  EXPECT_EQ(ErrorOf(wide), "s.json: image.width: expected an integer in [-2147483648, 2147483647]");
  std::string id = WithScale("null");
  id.replace(id.find("\"id\": 0"), 7, "\"id\": 4294967296");
  EXPECT_EQ(ErrorOf(id),
            "s.json: graph.nodes[0].id: expected an integer in [-2147483648, 2147483647]");
  std::string edge = WithScale("null");
  edge.replace(edge.find("[0, 1, 10.5]"), 12, "[-18446744073709551615, 1, 10.5]");
  EXPECT_NE(ErrorOf(edge).find("s.json: "), std::string::npos);
  EXPECT_EQ(ErrorOf(edge).find("no error"), std::string::npos);
}

TEST(Schema, FindNodesNamesEveryLandmarkWithTheLabelOrTheRoom) {
  navstack::Schema::Parts p;
  p.image_width = p.image_height = 10;
  p.nodes = {{0, navstack::NodeKind::kLandmark, "EXIT", {0, 0}},
             {1, navstack::NodeKind::kRoom, "1013", {1, 0}},
             {2, navstack::NodeKind::kLandmark, "exit", {2, 0}},
             {3, navstack::NodeKind::kLandmark, "STAIRS", {3, 0}}};
  const navstack::Schema s = navstack::Schema::Build(p);
  EXPECT_EQ(s.FindNodes("Exit"), (std::vector<int>{0, 2}));
  EXPECT_EQ(s.FindNodes("1013"), (std::vector<int>{1}));
  EXPECT_TRUE(s.FindNodes("1014").empty());
  EXPECT_EQ(s.FindNode("EXIT"), 0);
}

}  // namespace
