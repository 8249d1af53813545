// The one message an options struct's Validate gives for a bad field.
#pragma once

#include <string>

#include "common/error.h"
#include "common/num.h"

namespace wf {

// Throws InputError "<name> = <value>: <rule>" (e.g. "vo.max_features = 0: must be in [10, 5000]")
// unless ok.
inline void CheckOption(bool ok, const std::string& name, double value, const std::string& rule) {
  if (!ok) throw InputError(name + " = " + Num(value) + ": " + rule);
}

}  // namespace wf
