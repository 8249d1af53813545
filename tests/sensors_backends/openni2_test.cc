// The OpenNI2 backend is untested against frames (no device, no .oni file here); this checks only that
// a missing device or recording is a clear EnvironmentError.
#include "sensors/openni2_source.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace sensors {
namespace {

TEST(OpenNi2Source, MissingRecordingIsAClearEnvironmentError) {
  OpenNi2SourceOptions o;
  o.uri = "/nonexistent/recording.oni";
  try {
    OpenNi2Source s(o);
    FAIL() << "opened a file that does not exist";
  } catch (const wf::EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/recording.oni"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sensors
