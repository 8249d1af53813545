// libFuzzer target for the parsed-schema JSON reader (navstack/schema.h SchemaFromJson, which
// ReadSchema calls on a file's text).
//
// Properties checked, besides "no crash, no out-of-bounds read, no UB" (ASan, UBSan):
//  - the reader either returns or throws wf::InputError whose one-line message starts with the
//    source name; nlohmann's type_error or any other exception escapes and libFuzzer reports it;
//  - a schema read is what the file says: SchemaToJson of it, parsed, equals the input parsed (the
//    strict reader allows no extra keys, so nothing may be dropped, clamped or wrapped on the way);
//  - its own JSON reads back to the same JSON;
//  - the graph answers about it: every edge is in both nodes' neighbour lists, every room and room
//    node is found by its label.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "fuzz/fuzz_check.h"
#include "navstack/schema.h"

namespace {

using fuzz::Check;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  navstack::Schema s;
  try {
    s = navstack::SchemaFromJson(text, "schema.json");
  } catch (const wf::InputError& e) {
    fuzz::CheckMessage(e, "schema.json");
    return 0;
  }
  const std::string out = navstack::SchemaToJson(s);
  Check(nlohmann::json::parse(out) == nlohmann::json::parse(text),
        "the schema is what the file says");
  const navstack::Schema back = navstack::SchemaFromJson(out, "again");
  Check(navstack::SchemaToJson(back) == out, "its own JSON reads back the same");

  size_t adjacency = 0;
  for (const navstack::SchemaNode& n : s.nodes()) adjacency += s.Neighbours(n.id).size();
  Check(adjacency == 2 * s.edges().size(), "every edge in both neighbour lists");
  for (const navstack::SchemaRoom& r : s.rooms()) Check(s.FindRoom(r.label) == &r, "room found");
  for (const navstack::SchemaNode& n : s.nodes()) {
    if (n.kind != navstack::NodeKind::kRoom) continue;
    const int id = s.FindNode(n.label);
    Check(id >= 0 && s.nodes()[id].kind == navstack::NodeKind::kRoom &&
              s.nodes()[id].label == n.label,
          "room node found");
  }
  return 0;
}
