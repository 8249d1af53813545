// Whole-file I/O: writing outputs so that a reader never sees a half-written file, and reading a
// file's bytes in one call.
//
// Every output that a user or a later stage reads (images, JSON, logs at their end) goes through
// `WriteFileAtomically`: the bytes go to a temporary file beside the target, which is then renamed over
// it. A crash or a full disk leaves either the old file or no file, never a truncated one that looks
// complete.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace wf {

// Writes `bytes` to `path` atomically. Throws `InputError` naming the path when the folder does not
// exist or cannot be written.
void WriteFileAtomically(const std::filesystem::path& path, std::span<const unsigned char> bytes);
void WriteFileAtomically(const std::filesystem::path& path, std::string_view text);

// Creates `dir` (and parents) if needed and checks that a file can be created in it. Throws
// `InputError` naming the folder otherwise. Call it before expensive work so that a bad `--out` fails
// fast.
void EnsureWritableDirectory(const std::filesystem::path& dir);

// The file's bytes. Throws `InputError` "<path>: cannot be read" when it cannot be opened.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace wf
