// Every scalar scenario key, declared once: its YAML key, type, unit, range (or choices), the field
// of `Scenario` it sets, and one line of documentation. The default is the field's in-class default
// (read from a default-constructed Scenario, never written twice). The loader reads and validates
// these keys from this table, so a bad value is reported under the key the user wrote
// (`walker.perception_sigma_deg = 61: must be in [0, 60]`) before any work; `wayfinder params`
// prints the table.
//
// Keys that are not scalars (world.generate.seal_doors, start, goal, obstacles.items, paths) are
// read by the loader itself.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "scenarios/scenario.h"

namespace scenarios {

enum class TunableType { kReal, kInteger, kBool, kChoice };
// A number as the tables and messages write it: shortest form, up to 12 significant digits
// (4294967295, 0.05, 1.2).
std::string NumberText(double v);
std::string ToString(TunableType type);

struct Tunable {
  std::string key;   // dotted YAML path: "walker.speed_mps"
  TunableType type = TunableType::kReal;
  std::string unit;  // "m/s", "deg", "s", "Hz", "px", "" for none
  double min = 0, max = 0;
  bool min_open = false;  // (min, max] instead of [min, max]
  std::vector<std::string> choices;  // kChoice
  std::string doc;
  std::variant<double Scenario::*, std::optional<double> Scenario::*, int Scenario::*, unsigned Scenario::*,
               bool Scenario::*, std::string Scenario::*>
      field;

  // "[0, 60]", "(0, 3]", "on | off", "nearest | funnelled".
  std::string RangeText() const;
  // The default as written in YAML ("1.2", "on", "nearest", "none").
  std::string DefaultText() const;
  // The value in `s` as text, same format as DefaultText.
  std::string ValueText(const Scenario& s) const;
  // The section ("walker") and the leaf key ("speed_mps").
  std::string Section() const;
  std::string Leaf() const;
};

// Every tunable, in the order `wayfinder params` prints them.
const std::vector<Tunable>& Tunables();
// Null when `key` is not a tunable.
const Tunable* FindTunable(const std::string& key);

}  // namespace scenarios
