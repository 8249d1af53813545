// libFuzzer target for libfreenect's fakenect dump index (INDEX.txt, sensors/fakenect.h) and the
// camera file this project writes beside it (wayfinder_camera.txt). Every input goes through both.
//
// Properties checked, besides "no crash, no out-of-bounds read, no UB" (ASan, UBSan):
//  - a reader either returns or throws wf::InputError whose one-line message starts with the source
//    name; any other exception (std::stoull's out_of_range, say) escapes and libFuzzer reports it;
//  - every index entry is r, d or a; its file name is the line itself; its unix time and ticks are
//  the
//    ones the name spells; unix time never goes backwards and line numbers increase;
//  - the index written back line by line reads the same.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "fuzz/fuzz_check.h"
#include "sensors/fakenect.h"
#include "sensors/trajectory.h"

namespace {

using fuzz::Check;
using fuzz::CheckMessage;

void FuzzIndex(const std::string& text) {
  std::istringstream in(text);
  std::vector<sensors::FakenectIndexEntry> index;
  try {
    index = sensors::ReadFakenectIndex(in, "INDEX.txt");
  } catch (const wf::InputError& e) {
    CheckMessage(e, "INDEX.txt");
    return;
  }
  std::string again;
  for (size_t i = 0; i < index.size(); ++i) {
    const sensors::FakenectIndexEntry& e = index[i];
    Check(e.type == 'r' || e.type == 'd' || e.type == 'a', "type is r, d or a");
    Check(!e.file.empty() && e.file[0] == e.type && e.file[1] == '-', "name starts with type-");
    const size_t d2 = e.file.find('-', 2), dot = e.file.rfind('.');
    Check(d2 != std::string::npos && dot != std::string::npos && dot > d2, "name has -ticks.ext");
    Check(sensors::ParseTumTimestamp(e.file.substr(2, d2 - 2), "x") == e.unix_time, "unix time");
    Check(std::to_string(e.ticks) == e.file.substr(d2 + 1, dot - d2 - 1) ||
              std::stoull(e.file.substr(d2 + 1, dot - d2 - 1)) == e.ticks,
          "ticks are the name's");
    if (i > 0) {
      Check(e.unix_time >= index[i - 1].unix_time, "unix time does not go backwards");
      Check(e.line > index[i - 1].line, "lines increase");
    }
    again += e.file + "\n";
  }
  std::istringstream in2(again);
  const auto back = sensors::ReadFakenectIndex(in2, "again");
  Check(back.size() == index.size(), "index round trip size");
  for (size_t i = 0; i < index.size(); ++i) {
    Check(back[i].file == index[i].file && back[i].unix_time == index[i].unix_time &&
              back[i].ticks == index[i].ticks && back[i].type == index[i].type,
          "index round trip");
  }
}

void FuzzCamera(const std::string& text) {
  std::istringstream in(text);
  try {
    const sensors::CameraIntrinsics k = sensors::ReadFakenectCamera(in, "wayfinder_camera.txt");
    k.Validate("again");
  } catch (const wf::InputError& e) {
    CheckMessage(e, "wayfinder_camera.txt");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  FuzzIndex(text);
  FuzzCamera(text);
  return 0;
}
