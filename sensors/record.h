// Copying a stream into a log writer: the one loop behind RecordTum and RecordFakenect.
#pragma once

#include <optional>

#include "sensors/rgbd_source.h"

namespace sensors {

// Writes up to `max_frames` (0 = all) frames of `source` with `writer` (TumWriter, FakenectWriter:
// anything with Write(const RgbdFrame&), Finish() and frames_written()), finishes the log and returns
// the number of frames written. What `source` or `writer` throws propagates; the log is then left
// unfinished (its index file absent), never half-indexed.
template <typename Writer>
long RecordInto(RgbdSource& source, Writer& writer, long max_frames) {
  while (max_frames <= 0 || writer.frames_written() < max_frames) {
    std::optional<RgbdFrame> f = source.Next();
    if (!f) break;
    writer.Write(*f);
  }
  writer.Finish();
  return writer.frames_written();
}

}  // namespace sensors
