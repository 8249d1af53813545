// `wayfinder plan route`: instant goals and landmarks from one room to another on a parsed schema.
#include <CLI/CLI.hpp>

#include <cstdio>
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
    // nodes: the route is the shortest over them, at either end; say which one it took.
    const navstack::Route route = from_px_.empty()
                                      ? navstack::PlanRoute(schema, from_, to_)
                                      : navstack::PlanRouteFromPoint(schema, {from_px_[0], from_px_[1]}, to_);
    if (route.ok()) {
      const size_t froms = from_px_.empty() ? schema.FindNodes(from_).size() : 1;
      const size_t tos = schema.FindNodes(to_).size();
      if (froms > 1) std::printf("%s", Where(schema, route.node_path.front(), from_, froms).c_str());
      if (tos > 1) std::printf("%s", Where(schema, route.node_path.back(), to_, tos).c_str());
    }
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
