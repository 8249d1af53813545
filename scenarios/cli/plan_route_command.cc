// `wayfinder plan route`: instant goals and landmarks from one room to another on a parsed schema.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "common/error.h"
#include "navstack/route.h"
#include "scenarios/cli/command.h"

namespace wfcli {
namespace {

class PlanRouteCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("schema", schema_, "schema.json written by `wayfinder plan parse`")->required();
    app.add_option("--from", from_, "start room label (or landmark)");
    app.add_option("--from-px", from_px_,
                   "or a start point X,Y in plan pixels (a corridor): the route starts at the nearest hallway way point")
        ->delimiter(',')
        ->expected(2);
    app.add_option("--to", to_, "destination room label (or landmark: EXIT, STAIRS...; the nearest when printed several times)")
        ->required();
    app.footer("Example: wayfinder plan route schema.json --from 1013 --to 1005\n"
               "         wayfinder plan route schema.json --from-px 1280,180 --to 615");
  }

  int Run() override {
    if (from_.empty() == from_px_.empty()) throw wf::InputError("plan route: give --from LABEL or --from-px X,Y");
    const navstack::Schema schema = navstack::ReadSchema(schema_);
    // A landmark word printed several times (EXIT at each exit, "hall" along a corridor) names several
    // nodes: the route is the shortest over them, at either end, and says which one it took.
    const std::vector<int> froms = from_px_.empty() ? schema.FindNodes(from_) : std::vector<int>{-1};
    const std::vector<int> tos = schema.FindNodes(to_);
    navstack::Route route;
    std::string chosen;
    bool any = false;
    for (int a : froms) {
      for (int b : tos) {
        const navstack::Schema s = KeepOnly(KeepOnly(schema, from_, a), to_, b);
        navstack::Route r = from_px_.empty() ? navstack::PlanRoute(s, from_, to_)
                                             : navstack::PlanRouteFromPoint(s, {from_px_[0], from_px_[1]}, to_);
        if (r.ok() && (!any || r.length_px < route.length_px)) {
          route = std::move(r), any = true;
          chosen.clear();
          if (froms.size() > 1) chosen += Where(schema, a, from_, froms.size());
          if (tos.size() > 1) chosen += Where(schema, b, to_, tos.size());
        }
      }
    }
    if (!any) {
      route = from_px_.empty() ? navstack::PlanRoute(schema, from_, to_)
                               : navstack::PlanRouteFromPoint(schema, {from_px_[0], from_px_[1]}, to_);
    }
    if (!chosen.empty()) std::printf("%s", chosen.c_str());
    // The other nodes' temporary names ("hall#2") are not what the plan prints.
    static const std::regex kMark("#[0-9]+");
    for (navstack::InstantGoal& g : route.goals) {
      g.label = std::regex_replace(g.label, kMark, ""), g.what = std::regex_replace(g.what, kMark, "");
    }
    for (navstack::PassedLandmark& l : route.landmarks) l.label = std::regex_replace(l.label, kMark, "");
    if (route.status == navstack::RouteStatus::kUnknownFrom || route.status == navstack::RouteStatus::kUnknownTo) {
      throw wf::InputError(schema_ + ": " + route.message);
    }
    if (!route.ok()) {
      std::fprintf(stderr, "wayfinder: %s\n", route.message.c_str());
      return 1;
    }
    std::fputs(navstack::FormatRoute(route).c_str(), stdout);
    return 0;
  }

 private:
  // The schema with every other node that `label` names renamed "<label>#n", so that routing by
  // label takes node `keep` (unchanged when the label names one node or none, or keep < 0).
  static navstack::Schema KeepOnly(const navstack::Schema& s, const std::string& label, int keep) {
    const std::vector<int> same = s.FindNodes(label);
    if (keep < 0 || same.size() < 2) return s;
    navstack::Schema::Parts parts = s.parts();
    int k = 2;
    for (int id : same) {
      if (id != keep) parts.nodes[id].label.append("#").append(std::to_string(k++));
    }
    return navstack::Schema::Build(std::move(parts), "schema");
  }
  static std::string Where(const navstack::Schema& s, int id, const std::string& label, size_t count) {
    char line[160];
    std::snprintf(line, sizeof line, "%s: the one at %.0f,%.0f px (nearest of %zu)\n", label.c_str(),
                  s.nodes()[id].px.x(), s.nodes()[id].px.y(), count);
    return line;
  }

  std::string schema_, from_, to_;
  std::vector<double> from_px_;
};

}  // namespace

WAYFINDER_COMMAND("plan route", "shortest route between two rooms: instant goals and landmarks",
                  PlanRouteCommand);

}  // namespace wfcli
