// One conformance suite for every sensors::RgbdSource: each backend registers a factory and must pass
// the same checks (sizes, metres, 0 = no reading, timestamps that never decrease, intrinsics matching
// the frames, end-of-stream behaviour).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>

#include "sensors/rgbd_source.h"

namespace conformance {

struct SourceCase {
  std::string name;
  // Returns nullptr (with a reason) when the source cannot be made here, e.g. shared data absent.
  std::function<std::unique_ptr<sensors::RgbdSource>(std::string* skip_reason)> make;
  long expected_frames = -1;  // -1: any positive number
};

inline std::ostream& operator<<(std::ostream& os, const SourceCase& c) { return os << c.name; }

class RgbdSourceConformance : public ::testing::TestWithParam<SourceCase> {
 protected:
  std::unique_ptr<sensors::RgbdSource> Make() {
    std::string reason;
    auto s = GetParam().make(&reason);
    if (!s) ADD_FAILURE() << "skip:" << reason;
    return s;
  }
};

// Defined in conformance_checks.cc: the TEST_Ps themselves.
void LinkConformanceChecks();

}  // namespace conformance
