// A simulation whose state turns non-finite must not step forever: Avatar::Advance throws
// SimulationStalled (MuJoCo resets mjData, so sim time would never reach the end of the step).
#include <gtest/gtest.h>

#include <chrono>
#include <limits>

#include "common/error.h"
#include "sim/avatar.h"
#include "tests/sim_avatar/avatar_world.h"

namespace sim {
namespace {

struct World {
  AvatarOptions options;
  MjModelPtr model = LoadModelFromString(InjectAvatar(sim_test::kCorridorAndRoom, options));
  MjDataPtr data = MakeData(*model);
  belt_model::BeltGeometry geometry;
  belt_model::UserProfile profile;
};

TEST(SimStall, NonFiniteStateStopsAdvanceWithAReasonInsteadOfHanging) {
  World w;
  Avatar avatar(*w.model, *w.data, w.options, w.geometry, w.profile, 1, {{1.0, 0.0}, 0.0});
  avatar.Advance(std::chrono::milliseconds(100));
  EXPECT_NEAR(std::chrono::duration<double>(avatar.time()).count(), 0.1, 1e-9);
  // A position no physics can integrate: MuJoCo resets the state to time 0 at the next step.
  for (int i = 0; i < w.model->nq; ++i) w.data->qpos[i] = std::numeric_limits<double>::quiet_NaN();
  try {
    avatar.Advance(std::chrono::milliseconds(100));
    FAIL() << "Advance returned with sim time " << std::chrono::duration<double>(avatar.time()).count() << " s";
  } catch (const SimulationStalled& e) {
    EXPECT_NE(std::string(e.what()).find("stopped advancing at t = 0.100 s"), std::string::npos) << e.what();
  }
}

TEST(SimStall, NonFiniteStartIsBadInput) {
  World w;
  EXPECT_THROW(Avatar(*w.model, *w.data, w.options, w.geometry, w.profile, 1,
                      {{1.0, 0.0}, std::numeric_limits<double>::infinity()}),
               wf::InputError);
  EXPECT_THROW(Avatar(*w.model, *w.data, w.options, w.geometry, w.profile, 1,
                      {{std::numeric_limits<double>::quiet_NaN(), 0.0}, 0.0}),
               wf::InputError);
}

}  // namespace
}  // namespace sim
