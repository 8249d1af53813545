#include "sensors/oni_writer.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <system_error>

#include <unistd.h>

#include "common/error.h"
#include "sensors/record.h"

static_assert(std::endian::native == std::endian::little, "the .oni writer emits host-order fields");

namespace sensors {
namespace {

constexpr uint32_t kRecordMagic = 0x0052494E;  // "NIR\0"
constexpr size_t kRecordHeaderSize = 28;
constexpr size_t kFileHeaderSize = 24;
constexpr uint64_t kMaxFrameBytes = 1600ull * 1200 * 3;  // libOniFile's per-frame buffer

enum RecordType : uint32_t {
  kIntProperty = 0x03,
  kRealProperty = 0x04,
  kGeneralProperty = 0x06,
  kNodeRemoved = 0x07,
  kNodeDataBegin = 0x08,
  kNodeStateReady = 0x09,
  kNewData = 0x0A,
  kEnd = 0x0B,
  kNodeAdded = 0x0D,
  kSeekTable = 0x0E,
};

constexpr uint32_t FourCc(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
         uint32_t(uint8_t(s[3])) << 24;
}

// One record being assembled: header, fields; the payload is appended by the caller.
class Record {
 public:
  Record(uint32_t type, uint32_t node, uint64_t undo_pos = 0) {
    bytes_.reserve(128);
    U32(kRecordMagic);
    U32(type);
    U32(node);
    U32(0);  // fields size, set by Fields()
    U32(0);  // payload size
    U64(undo_pos);
  }
  Record& U32(uint32_t v) { return Raw(&v, 4); }
  Record& U64(uint64_t v) { return Raw(&v, 8); }
  Record& F64(double v) { return Raw(&v, 8); }
  Record& Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size() + 1));
    return Raw(s.c_str(), s.size() + 1);
  }
  Record& Raw(const void* p, size_t n) {
    const size_t at = bytes_.size();
    bytes_.resize(at + n);
    std::memcpy(bytes_.data() + at, p, n);
    return *this;
  }
  // Closes the fields; `payload_size` bytes follow the record in the file.
  const std::vector<uint8_t>& Fields(uint32_t payload_size = 0) {
    const uint32_t fields = static_cast<uint32_t>(bytes_.size());
    std::memcpy(bytes_.data() + 12, &fields, 4);
    std::memcpy(bytes_.data() + 16, &payload_size, 4);
    return bytes_;
  }

 private:
  std::vector<uint8_t> bytes_;
};

std::vector<uint8_t> IntProperty(uint32_t node, const std::string& name, uint64_t value) {
  Record r(kIntProperty, node);
  r.Str(name).U32(8).U64(value);
  return r.Fields();
}

std::vector<uint8_t> GeneralProperty(uint32_t node, const std::string& name, const void* data,
                                     uint32_t size) {
  Record r(kGeneralProperty, node);
  r.Str(name).U32(size).Raw(data, size);
  return r.Fields();
}

// OpenNI's 16z code, written from its decoder's rules: a first value as a raw u16, then bytes:
// 0x00-0xDF two 4-bit deltas (prev - cur + 6, 0..12), a low nibble 0xD ending on one delta and 0xF
// announcing a long form for the second pixel; 0xFF the long form for one pixel; 0xE1-0xEF a run of
// 1-15 pairs of unchanged pixels. The long form is one byte prev - cur + 192 (|delta| <= 63) or the
// value big-endian in two bytes (values < 0x8000).
void Encode16z(const uint16_t* in, size_t n, std::vector<uint8_t>& out) {
  out.clear();
  if (n == 0) return;
  out.push_back(static_cast<uint8_t>(in[0] & 0xFF));
  out.push_back(static_cast<uint8_t>(in[0] >> 8));
  int pending = -1;  // a first delta nibble waiting for its pair
  int run = 0;       // pairs of zero deltas not yet emitted
  auto flush_run = [&] {
    if (run > 0) out.push_back(static_cast<uint8_t>(0xE0 + run));
    run = 0;
  };
  uint16_t last = in[0];
  for (size_t i = 1; i < n; ++i) {
    const uint16_t cur = in[i];
    const int delta = int(last) - int(cur);
    if (delta >= -6 && delta <= 6) {
      const int nib = delta + 6;
      if (pending < 0) {
        pending = nib;
      } else {
        if (pending == 6 && nib == 6) {
          if (++run == 15) flush_run();
        } else {
          flush_run();
          out.push_back(static_cast<uint8_t>(pending << 4 | nib));
        }
        pending = -1;
      }
    } else {
      flush_run();
      out.push_back(pending < 0 ? uint8_t{0xFF} : static_cast<uint8_t>(pending << 4 | 0x0F));
      pending = -1;
      if (delta >= -63 && delta <= 63) {
        out.push_back(static_cast<uint8_t>(delta + 192));
      } else {
        out.push_back(static_cast<uint8_t>(cur >> 8));
        out.push_back(static_cast<uint8_t>(cur & 0xFF));
      }
    }
    last = cur;
  }
  if (pending >= 0) {
    flush_run();
    out.push_back(static_cast<uint8_t>(pending << 4 | 0x0D));
  }
  flush_run();
}

}  // namespace

void OniWriterOptions::Validate() const {
  if (fps < 1 || fps > 1000) {
    throw wf::InputError("oni.fps = " + std::to_string(fps) + ": must be in [1, 1000]");
  }
}

OniWriter::OniWriter(const std::filesystem::path& path, const OniWriterOptions& options)
    : path_(path), partial_(path.string() + ".partial"), options_(options) {
  options_.Validate();
  if (path.has_parent_path() && !std::filesystem::is_directory(path.parent_path())) {
    throw wf::InputError(path.string() + ": folder " + path.parent_path().string() +
                         " does not exist");
  }
  file_ = std::fopen(partial_.c_str(), "w+b");
  if (!file_) Fail("cannot be written (" + std::generic_category().message(errno) + ")");
  depth_.id = 1;
  image_.id = 2;
}

OniWriter::~OniWriter() {
  if (file_) std::fclose(file_);
  if (!finished_) {
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
}

void OniWriter::Fail(const std::string& what) const {
  throw wf::InputError("oni: " + path_.string() + ": " + what);
}

long OniWriter::Tell() { return ftello(file_); }

void OniWriter::Put(const std::vector<uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    Fail("write failed (" + std::generic_category().message(errno) + ")");
  }
}

void OniWriter::WriteNodeAdded(const Node& node, bool final_counts, uint64_t seek_table_pos) {
  const bool depth = node.id == depth_.id;
  const uint32_t codec = !depth ? FourCc("NONE")
                         : options_.depth_codec == OniDepthCodec::k16z ? FourCc("16zP")
                                                                       : FourCc("NONE");
  Record r(kNodeAdded, node.id);
  r.Str(depth ? "Depth" : "Image").U32(depth ? 2 : 3).U32(codec);
  if (final_counts) {
    r.U32(static_cast<uint32_t>(frames_)).U64(first_us_).U64(last_us_);
  } else {
    r.U32(UINT32_MAX).U64(0).U64(UINT64_MAX);  // rewritten by Finish()
  }
  r.U64(seek_table_pos);
  Put(r.Fields());
}

void OniWriter::WritePreamble() {
  const CameraIntrinsics& k = *intrinsics_;
  std::vector<uint8_t> header(kFileHeaderSize, 0);
  std::memcpy(header.data(), "NI10", 4);
  header[4] = 1;  // version 1.0.1.0: 64-bit record positions
  header[6] = 1;
  const uint64_t max_ts = UINT64_MAX;  // patched by Finish()
  const uint32_t max_node = 2;
  std::memcpy(header.data() + 12, &max_ts, 8);
  std::memcpy(header.data() + 20, &max_node, 4);
  Put(header);

  const uint32_t mode[3] = {static_cast<uint32_t>(k.width), static_cast<uint32_t>(k.height),
                            static_cast<uint32_t>(options_.fps)};
  const double fov[2] = {2.0 * std::atan(0.5 * k.width / k.fx), 2.0 * std::atan(0.5 * k.height / k.fy)};
  for (Node* node : {&depth_, &image_}) {
    const bool depth = node == &depth_;
    node->added_pos = Tell();
    WriteNodeAdded(*node, false, 0);
    const uint64_t bytes_per_pixel = depth ? 2 : 3;
    Put(IntProperty(node->id, "oniRequiredFrameSize", bytes_per_pixel * k.width * k.height));
    Put(IntProperty(node->id, "xnIsGenerating", 1));
    if (depth) {
      Put(IntProperty(node->id, "xnDeviceMaxDepth",
                      options_.depth_codec == OniDepthCodec::k16z ? 0x7FFF : 0xFFFF));
    }
    Put(IntProperty(node->id, "xnSupportedMapOutputModesCount", 1));
    Put(GeneralProperty(node->id, "xnSupportedMapOutputModes", mode, sizeof(mode)));
    Put(GeneralProperty(node->id, "xnMapOutputMode", mode, sizeof(mode)));
    // OpenNI 1 pixel formats: bit 3 / value 4 = 16-bit grey (depth), bit 0 / value 1 = RGB24.
    const uint32_t supported = depth ? 0x08 : 0x01;
    Put(GeneralProperty(node->id, "xnSupportedPixelFormats", &supported, 4));
    Put(IntProperty(node->id, "xnPixelFormat", depth ? 4 : 1));
    Put(IntProperty(node->id, "oniPixelFormat", depth ? 100 : 200));  // DEPTH_1_MM, RGB888
    Put(GeneralProperty(node->id, "xnFOV", fov, sizeof(fov)));
    // libOniFile drops every frame of a stream whose cropping was never recorded (it reads the
    // property per frame and gives up when it is missing): record "cropping off" as devices do.
    Put(IntProperty(node->id, "Cropping", 1));
    uint8_t cropping[12] = {};  // XnCropping: u32 enabled, u16 x, y, width, height
    const uint16_t size[2] = {static_cast<uint16_t>(k.width), static_cast<uint16_t>(k.height)};
    std::memcpy(cropping + 8, size, 4);
    Put(GeneralProperty(node->id, "xnCropping", cropping, sizeof(cropping)));
    Put(Record(kNodeStateReady, node->id).Fields());
  }
  for (Node* node : {&depth_, &image_}) {
    node->data_begin_pos = Tell();
    Put(Record(kNodeDataBegin, node->id).U32(UINT32_MAX).U64(UINT64_MAX).Fields());
  }
}

void OniWriter::WriteNewData(Node& node, uint64_t t_us, const std::vector<uint8_t>& payload) {
  const long pos = Tell();
  Record r(kNewData, node.id, static_cast<uint64_t>(node.last_data_pos));
  r.U64(t_us).U32(static_cast<uint32_t>(frames_ + 1));
  Put(r.Fields(static_cast<uint32_t>(payload.size())));
  Put(payload);
  node.last_data_pos = pos;
  node.index.emplace_back(t_us, static_cast<uint64_t>(pos));
}

void OniWriter::Write(const RgbdFrame& frame) {
  if (finished_) Fail("Write() after Finish()");
  const CameraIntrinsics& k = frame.intrinsics;
  const std::string at = "frame " + std::to_string(frames_ + 1) + ": ";
  if (frame.rgb.type() != CV_8UC3 || frame.depth_m.type() != CV_32FC1 ||
      frame.rgb.rows != k.height || frame.rgb.cols != k.width || frame.depth_m.size() != frame.rgb.size()) {
    Fail(at + "expected CV_8UC3 RGB and CV_32FC1 depth of the intrinsics' size");
  }
  if (!intrinsics_) {
    k.Validate("oni frame intrinsics");
    if (3ull * k.width * k.height > kMaxFrameBytes) {
      Fail(at + std::to_string(k.width) + "x" + std::to_string(k.height) +
           " exceeds OpenNI's player buffer (at most 1600x1200)");
    }
    intrinsics_ = k;
    WritePreamble();
  } else if (!(k == *intrinsics_)) {
    Fail(at + "intrinsics differ from the first frame's (one .oni stream has one camera)");
  }
  const auto ns = frame.timestamp.count();
  if (ns < 0) Fail(at + "negative timestamp");
  const uint64_t t_us = static_cast<uint64_t>((ns + 500) / 1000);
  if (frames_ > 0 && t_us < last_us_) Fail(at + "timestamp earlier than the previous frame's");

  // Colour first: a player pairing each depth frame with the latest colour frame gets frame N's.
  payload_.resize(3ull * k.width * k.height);
  for (int v = 0; v < k.height; ++v) {
    std::memcpy(payload_.data() + 3ull * k.width * v, frame.rgb.ptr(v), 3ull * k.width);
  }
  WriteNewData(image_, t_us, payload_);

  const bool z16 = options_.depth_codec == OniDepthCodec::k16z;
  const float max_mm = z16 ? 32767.0f : 65535.0f;
  mm_.resize(static_cast<size_t>(k.width) * k.height);
  for (int v = 0; v < k.height; ++v) {
    const float* row = frame.depth_m.ptr<float>(v);
    uint16_t* out = mm_.data() + static_cast<size_t>(k.width) * v;
    for (int u = 0; u < k.width; ++u) {
      const float mm = std::nearbyint(row[u] * 1000.0f);
      out[u] = (mm >= 1.0f && mm <= max_mm) ? static_cast<uint16_t>(mm) : uint16_t{0};
    }
  }
  if (z16) {
    Encode16z(mm_.data(), mm_.size(), payload_);
  } else {
    payload_.resize(mm_.size() * 2);
    std::memcpy(payload_.data(), mm_.data(), payload_.size());
  }
  WriteNewData(depth_, t_us, payload_);

  if (frames_ == 0) first_us_ = t_us;
  last_us_ = t_us;
  ++frames_;
}

void OniWriter::Finish() {
  if (finished_) return;
  if (frames_ == 0) Fail("the source gave no frames (OpenNI cannot play a recording without data)");
  std::vector<long> seek_pos;
  for (Node* node : {&depth_, &image_}) {
    Put(Record(kNodeRemoved, node->id, static_cast<uint64_t>(node->added_pos)).Fields());
    seek_pos.push_back(Tell());
    std::vector<uint8_t> table(20 * (node->index.size() + 1), 0);  // entry 0 is unused
    for (size_t i = 0; i < node->index.size(); ++i) {
      uint8_t* e = table.data() + 20 * (i + 1);
      std::memcpy(e, &node->index[i].first, 8);  // configuration id (4 bytes) stays 0
      std::memcpy(e + 12, &node->index[i].second, 8);
    }
    Put(Record(kSeekTable, node->id).Fields(static_cast<uint32_t>(table.size())));
    Put(table);
  }
  Put(Record(kEnd, 0).Fields());

  // Rewrite what only the end knows: frame counts, timestamps, seek tables (same record sizes).
  for (size_t i = 0; i < 2; ++i) {
    Node& node = i == 0 ? depth_ : image_;
    if (fseeko(file_, node.added_pos, SEEK_SET) != 0) Fail("seek failed");
    WriteNodeAdded(node, true, static_cast<uint64_t>(seek_pos[i]));
    if (fseeko(file_, node.data_begin_pos, SEEK_SET) != 0) Fail("seek failed");
    Put(Record(kNodeDataBegin, node.id).U32(static_cast<uint32_t>(frames_)).U64(last_us_).Fields());
  }
  if (fseeko(file_, 12, SEEK_SET) != 0 || std::fwrite(&last_us_, 8, 1, file_) != 1) {
    Fail("write failed");
  }
  const bool ok = std::fflush(file_) == 0 && fsync(fileno(file_)) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) Fail("write failed (" + std::generic_category().message(errno) + ")");
  std::error_code ec;
  std::filesystem::rename(partial_, path_, ec);
  if (ec) Fail("cannot rename " + partial_.string() + " (" + ec.message() + ")");
  finished_ = true;
}

long RecordOni(RgbdSource& source, const std::filesystem::path& path, long max_frames,
               const OniWriterOptions& options) {
  OniWriter writer(path, options);
  return RecordInto(source, writer, max_frames);
}

// ---- structural check ----------------------------------------------------------------------------

OniFileSummary InspectOniFile(const std::filesystem::path& path) {
  auto bad = [&](uint64_t at, const std::string& what) -> wf::InputError {
    return wf::InputError(path.string() + ": byte " + std::to_string(at) + ": " + what);
  };
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw wf::InputError(path.string() + ": cannot read (" + ec.message() + ")");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw wf::InputError(path.string() + ": cannot read");
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};

  uint8_t header[kFileHeaderSize];
  if (std::fread(header, 1, sizeof(header), f) != sizeof(header)) {
    throw bad(0, "shorter than the 24-byte .oni header");
  }
  if (std::memcmp(header, "NI10", 4) != 0) throw bad(0, "not an .oni recording (no NI10 magic)");
  if (!(header[4] == 1 && header[5] == 0 && header[6] == 1 && header[7] == 0)) {
    throw bad(4, "version " + std::to_string(header[4]) + "." + std::to_string(header[5]) + "." +
                     std::to_string(header[6] | header[7] << 8) +
                     " (only the 64-bit layout 1.0.1.x is read here)");
  }
  OniFileSummary s;
  std::memcpy(&s.max_timestamp_us, header + 12, 8);
  uint32_t max_node = 0;
  std::memcpy(&max_node, header + 20, 4);
  std::vector<int> stream_of_node(static_cast<size_t>(max_node) + 1, -1);

  uint64_t pos = kFileHeaderSize;
  bool ended = false;
  std::vector<uint8_t> fields;
  while (!ended) {
    uint8_t h[kRecordHeaderSize];
    if (pos + kRecordHeaderSize > size) {
      throw bad(pos, "truncated: record header past the end of the file (" + std::to_string(size) +
                         " bytes, no End record)");
    }
    if (fseeko(f, static_cast<off_t>(pos), SEEK_SET) != 0 || std::fread(h, 1, sizeof(h), f) != sizeof(h)) {
      throw bad(pos, "read failed");
    }
    uint32_t magic, type, node, fields_size, payload_size;
    std::memcpy(&magic, h, 4);
    std::memcpy(&type, h + 4, 4);
    std::memcpy(&node, h + 8, 4);
    std::memcpy(&fields_size, h + 12, 4);
    std::memcpy(&payload_size, h + 16, 4);
    if (magic != kRecordMagic) throw bad(pos, "no record here (bad magic): corrupt file");
    if (fields_size < kRecordHeaderSize || fields_size > (1u << 20)) {
      throw bad(pos, "record fields size " + std::to_string(fields_size) + " is invalid");
    }
    const uint64_t end = pos + fields_size + payload_size;
    if (end > size) {
      throw bad(pos, "truncated: record of type " + std::to_string(type) + " needs " +
                         std::to_string(fields_size + uint64_t(payload_size)) + " bytes, the file ends " +
                         std::to_string(size - pos) + " bytes later");
    }
    fields.resize(fields_size - kRecordHeaderSize);
    if (!fields.empty() && std::fread(fields.data(), 1, fields.size(), f) != fields.size()) {
      throw bad(pos, "read failed");
    }
    if ((type != kEnd && node > max_node) || type == 0 || type > kSeekTable) {
      throw bad(pos, "record type " + std::to_string(type) + " for node " + std::to_string(node) +
                         " is invalid (header says at most node " + std::to_string(max_node) + ")");
    }
    if (type == kNodeAdded) {
      uint32_t len = 0;
      if (fields.size() < 4) throw bad(pos, "NodeAdded record too short");
      std::memcpy(&len, fields.data(), 4);
      if (len == 0 || fields.size() < 4 + len + 4 + 4 + 4 + 8 + 8 + 8) throw bad(pos, "NodeAdded record malformed");
      OniFileSummary::Stream st;
      st.name.assign(reinterpret_cast<const char*>(fields.data() + 4), len - 1);
      std::memcpy(&st.node_type, fields.data() + 4 + len, 4);
      st.codec.assign(reinterpret_cast<const char*>(fields.data() + 8 + len), 4);
      std::memcpy(&st.frames, fields.data() + 12 + len, 4);
      stream_of_node[node] = static_cast<int>(s.streams.size());
      s.streams.push_back(st);
    } else if (type == kNewData) {
      if (stream_of_node[node] < 0) throw bad(pos, "data for node " + std::to_string(node) + " before it was added");
      OniFileSummary::Stream& st = s.streams[static_cast<size_t>(stream_of_node[node])];
      uint64_t t_us = 0;
      uint32_t frame = 0;
      if (fields.size() < 12) throw bad(pos, "NewData record too short");
      std::memcpy(&t_us, fields.data(), 8);
      std::memcpy(&frame, fields.data() + 8, 4);
      ++st.data_records;
      if (frame == 0 || frame > st.frames) {
        throw bad(pos, st.name + " frame number " + std::to_string(frame) + " outside 1.." +
                           std::to_string(st.frames));
      }
      if (t_us > s.max_timestamp_us) throw bad(pos, st.name + " timestamp beyond the header's maximum");
    } else if (type == kEnd) {
      ended = true;
    }
    ++s.records;
    pos = end;
  }
  for (const auto& st : s.streams) {
    if (st.data_records != static_cast<long>(st.frames)) {
      throw wf::InputError(path.string() + ": stream " + st.name + " declares " +
                           std::to_string(st.frames) + " frames but holds " +
                           std::to_string(st.data_records));
    }
  }
  return s;
}

}  // namespace sensors
