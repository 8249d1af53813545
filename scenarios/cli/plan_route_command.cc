// `wayfinder plan route`: instant goals and landmarks from one room to another on a parsed schema.
#include <CLI/CLI.hpp>

#include <cstdio>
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
    app.add_option("--to", to_, "destination room label (or landmark)")->required();
    app.footer("Example: wayfinder plan route schema.json --from 1013 --to 1005\n"
               "         wayfinder plan route schema.json --from-px 1280,180 --to 615");
  }

  int Run() override {
    if (from_.empty() == from_px_.empty()) throw wf::InputError("plan route: give --from LABEL or --from-px X,Y");
    const navstack::Schema schema = navstack::ReadSchema(schema_);
    const navstack::Route route = from_px_.empty()
                                      ? navstack::PlanRoute(schema, from_, to_)
                                      : navstack::PlanRouteFromPoint(schema, {from_px_[0], from_px_[1]}, to_);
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
  std::string schema_, from_, to_;
  std::vector<double> from_px_;
};

}  // namespace

WAYFINDER_COMMAND("plan route", "shortest route between two rooms: instant goals and landmarks",
                  PlanRouteCommand);

}  // namespace wfcli
