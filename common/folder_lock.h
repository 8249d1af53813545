// One writer per output folder. A run folder (`wayfinder run --out DIR`) is held by one process at a
// time through an advisory lock (flock) on DIR/.wayfinder.lock, so that two runs into the same
// folder cannot interleave their files: the second fails at once with a wf::InputError naming the
// folder and the holder's pid. The lock goes with the process (its file descriptor), so a run that
// crashes or is killed never leaves a stale lock; the empty lock file itself stays behind.
#pragma once

#include <filesystem>

namespace wf {

class FolderLock {
 public:
  // Creates `dir` if needed and takes its lock. Throws InputError when another process holds it or
  // the folder cannot be written.
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  static constexpr const char* kFileName = ".wayfinder.lock";

 private:
  int fd_ = -1;
};

}  // namespace wf
