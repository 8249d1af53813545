// `wayfinder`: one executable, git-style subcommands. See command.h for how they are declared.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "common/error.h"
#include "common/heap.h"
#include "scenarios/cli/command.h"

namespace wfcli {
namespace {

std::vector<CommandSpec>& Registry() {
  static std::vector<CommandSpec> specs;
  return specs;
}

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::istringstream in(path);
  for (std::string part; in >> part;) parts.push_back(part);
  return parts;
}

}  // namespace

bool RegisterCommand(CommandSpec spec) {
  Registry().push_back(std::move(spec));
  return true;
}

const std::vector<CommandSpec>& RegisteredCommands() { return Registry(); }

}  // namespace wfcli

int main(int argc, char** argv) {
  using namespace wfcli;
  wf::KeepFreedHeapMemory();  // images are allocated per frame and per plan pass: no page faults each time
  CLI::App app{"Wayfinder: indoor navigation aid for blind and visually impaired walkers, and the "
               "simulator that tests it."};
  app.set_version_flag("--version", std::string("wayfinder ") + WAYFINDER_VERSION);
  app.require_subcommand(1);

  // Groups first (sorted by path, so "world" precedes "world generate"), then leaf commands.
  std::vector<const CommandSpec*> specs;
  for (const CommandSpec& s : RegisteredCommands()) specs.push_back(&s);
  std::stable_sort(specs.begin(), specs.end(),
                   [](const CommandSpec* a, const CommandSpec* b) { return a->path < b->path; });
  std::map<std::string, CLI::App*> apps;
  std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> commands;
  for (const CommandSpec* spec : specs) {
    const std::vector<std::string> parts = SplitPath(spec->path);
    CLI::App* parent = &app;
    std::string prefix;
    for (size_t i = 0; i < parts.size(); ++i) {
      prefix += (i ? " " : "") + parts[i];
      auto it = apps.find(prefix);
      if (it == apps.end()) {
        CLI::App* sub = parent->add_subcommand(parts[i], i + 1 == parts.size() ? spec->summary : "");
        it = apps.emplace(prefix, sub).first;
      } else if (i + 1 == parts.size() && !spec->summary.empty()) {
        it->second->description(spec->summary);
      }
      parent = it->second;
    }
    if (spec->make) {
      std::unique_ptr<Command> command = spec->make();
      command->Configure(*parent);
      commands.emplace_back(parent, std::move(command));
    } else {
      parent->require_subcommand(1);
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print as CLI11 formats them; a bad flag or value is one line naming it.
    if (e.get_exit_code() == 0) return app.exit(e);
    if (argc == 1) {  // a bare `wayfinder`: the list of subcommands
      std::fprintf(stderr, "%s", app.help().c_str());
      return 2;
    }
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    std::string command = "wayfinder";
    for (const CLI::App* sub = &app; sub;) {
      const std::vector<const CLI::App*> parsed = sub->get_subcommands([](const CLI::App* a) { return a->parsed(); });
      sub = parsed.empty() ? nullptr : parsed.front();
      if (sub) command += " " + sub->get_name();
    }
    std::fprintf(stderr, "wayfinder: %s (see %s --help)\n", what.c_str(), command.c_str());
    return 2;
  }
  try {
    for (auto& [sub, command] : commands) {
      if (sub->parsed()) return command->Run();
    }
  } catch (const wf::InputError& e) {
    std::fprintf(stderr, "wayfinder: %s\n", e.what());
    return 2;
  } catch (const wf::EnvironmentError& e) {
    std::fprintf(stderr, "wayfinder: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wayfinder: unexpected error: %s\n", e.what());
    return 3;
  }
  return 2;
}
