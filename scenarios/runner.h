// Runs one scenario end to end, headless: builds (or takes from the cache) the world, lets the stack
// parse the plan image into its own schema and route on it, then runs the closed loop in lockstep sim
// time: render the waist RGB-D camera -> navstack::Navigator (oracle localisation, obstacle
// perception, Fajen-Warren prediction, guidance, cue policy) -> SimBelt -> simulated walker -> physics.
// Near a door goal navstack::DoorSignCheck asks for a head-camera RGB frame now and then (scenario
// key sensors.head_camera, on by default): it is rendered at 640x480 from the same sim state and read
// for the door's sign; the verdict is spoken and logged like the navigator's events.
//
// The plan's truth is used only here: to build the world, to place the walker and the obstacles, and
// to score the run. The stack sees the plan image, the registration (plan pixels -> world, given by
// the scenario because localisation is oracle) and the sensor streams.
//
// A run holds its folder (wf::FolderLock: a second run into it fails with wf::InputError), prepares
// everything a bad input could break (world, start, obstacles) before writing anything, then deletes
// the files an earlier run wrote there (its own kinds only) and writes its own. A run that stops
// part-way (signal, time limit, simulated time that stops advancing, an error) leaves metrics.json
// marked incomplete with the reason.
//
// Outputs in `out_dir`: metrics.json (metrics.h), trajectory.csv, events.log, voice/*.wav, plan.png,
// trajectory.png and report.html (report.h), frames/ when the scenario saves frames. Logs are written
// as the run goes; metrics.json is written last (atomically), marked incomplete when the run was
// interrupted or hit its time limit.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "scenarios/metrics.h"
#include "scenarios/scenario.h"
#include "worlds/plan_generator.h"

namespace scenarios {

struct RunOptions {
  std::filesystem::path out_dir;
  std::filesystem::path cache_dir;            // worlds by content hash; empty = DefaultCacheDir()
  const std::atomic<bool>* interrupt = nullptr;  // set (e.g. by SIGINT or SIGTERM) to stop the run early
  const std::atomic<int>* interrupt_signal = nullptr;  // the signal that set it, named in events.log
  bool voice = true;                          // synthesise WAVs with espeak-ng
  bool report = true;                         // trajectory.png and report.html
  std::optional<int> width, height;           // override the scenario's sensor resolution (benchmarks)
  std::optional<double> max_sim_s;            // stop (incomplete) after this much sim time (benchmarks)
  std::function<void(const std::string&)> progress;  // one line now and then, may be null
};

// $WAYFINDER_CACHE_DIR, else $XDG_CACHE_HOME/wayfinder/worlds, else ~/.cache/wayfinder/worlds.
std::filesystem::path DefaultCacheDir();

// Throws wf::InputError for bad input found while preparing (missing plan files, a goal label that
// neither the plan nor the parsed schema knows, a start inside a wall), wf::EnvironmentError when EGL
// or tesseract cannot start. Expected bad outcomes (no route, labels the parser did not read, walker
// stuck) are results, not exceptions.
Metrics RunScenario(const Scenario& scenario, const RunOptions& options);

// The generated floor a scenario with world.generate runs on: its plan generator options (the clean
// plan, never the snapshot look: the registration is the clean plan's). Validated.
worlds::PlanGeneratorOptions PlanOptionsFor(const Scenario& scenario);

// A one-screen summary of a run's metrics.
std::string FormatSummary(const Metrics& m, const std::filesystem::path& out_dir);

}  // namespace scenarios
