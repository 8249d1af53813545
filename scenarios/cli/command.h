// How subcommands of `wayfinder` are declared.
//
// A subcommand is a class deriving from `Command` in its own file in scenarios/cli/, registered with
// `WAYFINDER_COMMAND("world generate", "one-line summary", GenerateCommand)`. A name with spaces nests:
// "world generate" becomes `wayfinder world generate`, under a group `world` that the first such
// registration creates. Describe a group with `WAYFINDER_COMMAND_GROUP("world", "summary")`.
//
// Exit statuses, the same for every subcommand: 0 success (or the pass criteria hold), 1 a completed
// run whose outcome is a failure, 2 bad input (wf::InputError, a bad flag), 3 a broken environment
// (wf::EnvironmentError: no EGL, a device gone). main() prints errors as one line: `wayfinder: ...`.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace wfcli {

class Command {
 public:
  virtual ~Command() = default;
  // Declares the options on `app` (the subcommand's own CLI::App); values bind to members.
  virtual void Configure(CLI::App& app) = 0;
  // Runs after a successful parse; returns the exit status.
  virtual int Run() = 0;
};

struct CommandSpec {
  std::string path;  // "render", "world generate"
  std::string summary;
  std::unique_ptr<Command> (*make)() = nullptr;  // null for a group
};

// Registration happens during static initialisation; returns true so it can initialise a variable.
bool RegisterCommand(CommandSpec spec);
const std::vector<CommandSpec>& RegisteredCommands();

}  // namespace wfcli

#define WAYFINDER_CONCAT_INNER(a, b) a##b
#define WAYFINDER_CONCAT(a, b) WAYFINDER_CONCAT_INNER(a, b)
#define WAYFINDER_COMMAND(path, summary, Type)                                          \
  static const bool WAYFINDER_CONCAT(wayfinder_command_, __LINE__) = ::wfcli::RegisterCommand( \
      {path, summary, []() -> std::unique_ptr<::wfcli::Command> { return std::make_unique<Type>(); }})
#define WAYFINDER_COMMAND_GROUP(path, summary)                                          \
  static const bool WAYFINDER_CONCAT(wayfinder_group_, __LINE__) =                      \
      ::wfcli::RegisterCommand({path, summary, nullptr})
