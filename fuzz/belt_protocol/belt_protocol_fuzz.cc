// libFuzzer target for the belt protocol decoder (belt_model/belt_protocol.h).
//
// Properties checked on every input, besides "no crash, no out-of-bounds read, no UB" (ASan, UBSan):
//  - DecodeFrame never claims more bytes than it was given;
//  - a decoded message re-encodes to exactly the bytes it came from (the encoding is canonical), and
//    those decode to the same message;
//  - FrameReader fed the same bytes in pieces (sizes taken from the input) yields the same sequence of
//    results as DecodeFrame applied frame after frame.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "belt_model/belt_protocol.h"
#include "fuzz/fuzz_check.h"

namespace {

using belt_model::protocol::DecodeFrame;
using belt_model::protocol::DecodeResult;
using belt_model::protocol::EncodeFrame;
using belt_model::protocol::FrameReader;

using fuzz::Check;

struct Outcome {
  DecodeResult::Status status;
  belt_model::protocol::ErrorCode error;
  bool operator==(const Outcome&) const = default;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> input(data, size);

  // Frame after frame over the whole input.
  std::vector<Outcome> direct;
  size_t pos = 0;
  while (pos < size) {
    const DecodeResult r = DecodeFrame(input.subspan(pos));
    Check(r.consumed <= size - pos, "consumed within input");
    direct.push_back({r.status, r.error});
    if (r.status == DecodeResult::Status::kMessage) {
      Check(r.consumed > 0, "a message consumes bytes");
      const std::vector<uint8_t> again = EncodeFrame(r.message);
      Check(again.size() == r.consumed &&
                std::equal(again.begin(), again.end(), input.begin() + static_cast<std::ptrdiff_t>(pos)),
            "canonical re-encoding");
      const DecodeResult r2 = DecodeFrame(again);
      Check(r2.status == DecodeResult::Status::kMessage && r2.message == r.message, "round trip");
    }
    if (r.status == DecodeResult::Status::kError && r.in_step) Check(r.consumed > 0, "in-step skip");
    if (r.status == DecodeResult::Status::kNeedMore ||
        (r.status == DecodeResult::Status::kError && !r.in_step)) {
      break;
    }
    pos += r.consumed;
  }

  // The same bytes through the stream reader, in pieces of 1..16 bytes chosen by the input itself.
  FrameReader reader;
  std::vector<Outcome> streamed;
  size_t fed = 0;
  size_t k = 0;
  bool done = false;
  while (!done) {
    const size_t piece = size == 0 ? 0 : std::min<size_t>(size - fed, 1 + data[k++ % size] % 16);
    reader.Append(input.subspan(fed, piece));
    fed += piece;
    while (true) {
      const DecodeResult r = reader.Next();
      if (r.status == DecodeResult::Status::kNeedMore) break;
      streamed.push_back({r.status, r.error});
      if (r.status == DecodeResult::Status::kError && !r.in_step) {
        done = true;
        break;
      }
    }
    if (fed == size) done = true;
  }
  const DecodeResult end = reader.AtEndOfStream();
  if (!direct.empty() && direct.back().status == DecodeResult::Status::kNeedMore) {
    direct.pop_back();  // the reader reports the unfinished tail at end of stream instead
    Check(end.status == DecodeResult::Status::kError, "unfinished tail is truncated");
  }
  Check(direct == streamed, "stream reader agrees with frame-by-frame decoding");
  return 0;
}
