// `wayfinder params [--json]`: every scalar scenario key, one a line (key, type, unit, range, default,
// doc), straight from the declarations in scenarios/tunables.h.
#include <CLI/CLI.hpp>

#include <cstdio>

#include <nlohmann/json.hpp>

#include "scenarios/cli/command.h"
#include "scenarios/tunables.h"

namespace wfcli {
namespace {

class ParamsCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_flag("--json", json_, "print a JSON list instead of a table");
    app.footer("Each key is written in a scenario YAML file under its section, e.g. walker: {speed_mps: 1.0}.\n"
               "Example: wayfinder params | grep belt.");
  }

  int Run() override {
    const std::vector<scenarios::Tunable>& all = scenarios::Tunables();
    if (json_) {
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const scenarios::Tunable& t : all) {
        nlohmann::ordered_json j;
        j["key"] = t.key;
        j["type"] = scenarios::ToString(t.type);
        j["unit"] = t.unit;
        j["range"] = t.RangeText();
        if (t.type == scenarios::TunableType::kReal || t.type == scenarios::TunableType::kInteger) {
          j["min"] = t.min;
          j["max"] = t.max;
          j["min_open"] = t.min_open;
        }
        if (t.type == scenarios::TunableType::kChoice) j["choices"] = t.choices;
        j["default"] = t.DefaultText();
        j["doc"] = t.doc;
        list.push_back(j);
      }
      std::printf("%s\n", list.dump(2).c_str());
      return 0;
    }
    std::printf("%-32s %-8s %-5s %-24s %-9s %s\n", "key", "type", "unit", "range", "default", "what it sets");
    for (const scenarios::Tunable& t : all) {
      std::printf("%-32s %-8s %-5s %-24s %-9s %s\n", t.key.c_str(), scenarios::ToString(t.type).c_str(),
                  t.unit.empty() ? "-" : t.unit.c_str(), t.RangeText().c_str(), t.DefaultText().c_str(), t.doc.c_str());
    }
    return 0;
  }

 private:
  bool json_ = false;
};

}  // namespace

WAYFINDER_COMMAND("params", "list every scenario key that tunes a run: type, unit, range, default", ParamsCommand);

}  // namespace wfcli
