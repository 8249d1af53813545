// libFuzzer target for the plan truth reader (worlds/plan_truth.h, PlanTruthFromJson).
//
// Besides "no crash, no out-of-bounds access, no UB" (ASan, UBSan), on every input:
//  - the reader either returns a truth or throws wf::InputError with a one-line message naming the
//    source, never any other exception (nlohmann's number overflow was one);
//  - a truth it returns passes Validate, and writing it (PlanTruthToJson) and reading that back gives
//    the same JSON again (the writer's output is a fixed point of read-then-write).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "fuzz/fuzz_check.h"
#include "worlds/plan_truth.h"

namespace {

using fuzz::Check;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  worlds::PlanTruth truth;
  try {
    truth = worlds::PlanTruthFromJson(text, "fuzz.json");
  } catch (const wf::InputError& e) {
    const std::string what = e.what();
    Check(what.rfind("fuzz.json", 0) == 0, "errors name the source");
    Check(what.find('\n') == std::string::npos, "one-line error");
    return 0;
  }
  truth.Validate("fuzz.json");
  const std::string once = worlds::PlanTruthToJson(truth);
  std::string twice;
  try {
    twice = worlds::PlanTruthToJson(worlds::PlanTruthFromJson(once, "again.json"));
  } catch (const wf::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    Check(false, "a written truth reads back");
  }
  Check(once == twice, "read-then-write is a fixed point");
  return 0;
}
