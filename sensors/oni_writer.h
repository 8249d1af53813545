// OpenNI's recording format (.oni, "NI10" version 1.0.1.0) as a sink, and a structural check of such files.
//
// OniWriter writes any RgbdSource's frames as an .oni file that OpenNI2's own file driver (libOniFile,
// Debian libopenni2-0) plays back, so every OpenNI2 application (NiViewer, OpenNi2Source, ...) can
// consume simulated runs and recorded logs. Layout, all little-endian:
//   file header: "NI10", version {1, 0, 1, 0}, max timestamp (u64, us), max node id (u32) = 24 bytes;
//   records "NIR\0" | type | node id | fields size | payload size (u32 each) | undo position (u64),
//   then the fields, then the payload. Two generator nodes: 1 "Depth" (OpenNI 1 node type 2,
//   DEPTH_1_MM, 16-bit millimetres, codec "16zP" or "NONE") and 2 "Image" (type 3, RGB888, "NONE"),
//   each announced by NodeAdded (frame count, first/last timestamp, seek table position) and the
//   properties libOniFile maps to stream properties: oniRequiredFrameSize, xnIsGenerating,
//   xnDeviceMaxDepth, xnSupportedMapOutputModes(Count), xnMapOutputMode {W, H, fps},
//   xnSupportedPixelFormats, xnPixelFormat, oniPixelFormat, xnFOV {hfov, vfov} (radians, doubles),
//   Cropping and xnCropping (off: libOniFile drops every frame of a stream without it), then
//   NodeStateReady and NodeDataBegin. Per frame: the Image NewData, then the Depth NewData, both
//   with the frame's timestamp (microseconds) and the 1-based frame number. At the end: NodeRemoved,
//   SeekTable ((frames + 1) entries of {u64 timestamp, u32 configuration 0, u64 record position}) per
//   node, End; the NodeAdded records and the header are then rewritten with the final counts.
//
// What the format cannot carry: the principal point (OpenNI keeps only the fields of view, so a player
// assumes a centred principal point), poses, and depth beyond the codec's range (see OniWriterOptions).
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sensors/rgbd_source.h"

namespace sensors {

enum class OniDepthCodec {
  kUncompressed,  // "NONE": 2 bytes per pixel, any depth up to 65.535 m
  k16z,           // "16zP": OpenNI's lossless delta/run-length code, depth up to 32.767 m
};

struct OniWriterOptions {
  OniDepthCodec depth_codec = OniDepthCodec::k16z;
  // Nominal rate written into the video mode (OpenNI's players pace real-time playback by the frame
  // timestamps, not by this).
  int fps = 30;  // [1, 1000]
  void Validate() const;  // throws wf::InputError naming the field
};

// Writes frames as an .oni recording. The file is written to `<path>.partial` and renamed to `path`
// by Finish(), so a run that stops early leaves no file that looks complete (the destructor removes
// the partial file). Every frame must have the first frame's size and intrinsics, and a timestamp >= 0
// (microsecond resolution: nanoseconds are rounded). Depth is stored as millimetres rounded to the
// nearest; readings that round to 0 or exceed the codec's range are written as 0 (no reading). Sizes up
// to libOniFile's record buffer (width * height * 3 <= 1600 * 1200 * 3). Throws wf::InputError naming
// the file for a frame that breaks this, or when the file cannot be written. Not thread-safe.
class OniWriter {
 public:
  explicit OniWriter(const std::filesystem::path& path, const OniWriterOptions& options = {});
  ~OniWriter();
  OniWriter(const OniWriter&) = delete;
  OniWriter& operator=(const OniWriter&) = delete;

  void Write(const RgbdFrame& frame);
  // Throws wf::InputError when no frame was written (OpenNI cannot play a recording without data).
  void Finish();
  long frames_written() const { return frames_; }

 private:
  struct Node {
    uint32_t id = 0;
    long added_pos = 0, data_begin_pos = 0, last_data_pos = 0;
    std::vector<std::pair<uint64_t, uint64_t>> index;  // (timestamp us, record position)
  };
  void WritePreamble();
  void WriteNodeAdded(const Node& node, bool final_counts, uint64_t seek_table_pos);
  void WriteNewData(Node& node, uint64_t t_us, const std::vector<uint8_t>& payload);
  long Tell();
  void Put(const std::vector<uint8_t>& bytes);
  [[noreturn]] void Fail(const std::string& what) const;

  std::filesystem::path path_, partial_;
  OniWriterOptions options_;
  std::FILE* file_ = nullptr;
  Node depth_, image_;
  std::optional<CameraIntrinsics> intrinsics_;
  uint64_t first_us_ = 0, last_us_ = 0;
  long frames_ = 0;
  bool finished_ = false;
  std::vector<uint16_t> mm_;
  std::vector<uint8_t> payload_;
};

long RecordOni(RgbdSource& source, const std::filesystem::path& path, long max_frames = 0,
               const OniWriterOptions& options = {});

// What a structural walk over an .oni file finds (no payload is decoded).
struct OniFileSummary {
  struct Stream {
    std::string name;     // "Depth", "Image", ...
    int node_type = 0;    // OpenNI 1 node type: 2 depth, 3 image, 5 IR
    std::string codec;    // four characters: "NONE", "16zP", "16zT", "JPEG", ...
    uint32_t frames = 0;  // as the NodeAdded record declares
    long data_records = 0;
  };
  std::vector<Stream> streams;
  uint64_t max_timestamp_us = 0;  // from the file header
  long records = 0;
};

// Walks every record of `path` (header, record magic and sizes, an End record, each stream's data
// records matching its declared frame count). Throws wf::InputError naming the file and the byte
// offset for a file that is not an .oni recording, is truncated or inconsistent.
OniFileSummary InspectOniFile(const std::filesystem::path& path);

}  // namespace sensors
