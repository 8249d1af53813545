#include "sim/contacts.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace sim {

const char* ContactKindName(ContactKind kind) { return kind == ContactKind::kScrape ? "scrape" : "obstacle"; }

ContactKind ContactKindOf(std::string_view geom) {
  return geom == "wall" || geom.starts_with("wall_") ? ContactKind::kScrape : ContactKind::kObstacle;
}

std::vector<ContactEvent> MergeContacts(const std::vector<Touch>& touches, std::chrono::nanoseconds free) {
  if (free.count() < 0) throw std::invalid_argument("MergeContacts: free must be >= 0");
  std::vector<const Touch*> order;
  for (const Touch& t : touches) order.push_back(&t);
  std::stable_sort(order.begin(), order.end(), [](const Touch* a, const Touch* b) { return a->start < b->start; });
  std::vector<ContactEvent> events;
  std::optional<size_t> open[2];  // the latest event of each kind
  for (const Touch* t : order) {
    const ContactKind kind = ContactKindOf(t->geom);
    std::optional<size_t>& o = open[static_cast<int>(kind)];
    if (o && t->start - events[*o].end < free) {
      ContactEvent& e = events[*o];
      e.end = std::max(e.end, t->end);
      e.depth_m = std::max(e.depth_m, t->depth_m);
      e.speed_mps = std::max(e.speed_mps, t->speed_mps);
      ++e.touches;
      continue;
    }
    ContactEvent e;
    e.kind = kind;
    e.start = t->start;
    e.end = t->end;
    e.position_m = t->position_m;
    e.geom = t->geom;
    e.depth_m = t->depth_m;
    e.speed_mps = t->speed_mps;
    e.touches = 1;
    o = events.size();
    events.push_back(e);
  }
  std::stable_sort(events.begin(), events.end(), [](const ContactEvent& a, const ContactEvent& b) {
    return a.start != b.start ? a.start < b.start : a.kind == ContactKind::kObstacle && b.kind != a.kind;
  });
  return events;
}

}  // namespace sim
