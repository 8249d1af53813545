#include "belt_model/recording_belt.h"

namespace belt_model {

long RecordingBelt::changes() const {
  long n = 0;
  for (size_t i = 0; i < commands_.size(); ++i) {
    if (i == 0 || !(commands_[i].command == commands_[i - 1].command)) ++n;
  }
  return n;
}

}  // namespace belt_model
