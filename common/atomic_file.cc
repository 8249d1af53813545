#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

#include "common/error.h"

namespace wf {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path, std::span<const unsigned char> bytes) {
  // The temporary name carries the pid so that parallel runs writing beside each other never collide.
  // (Built with append rather than operator+ on a temporary: GCC 12 warns falsely on the latter.)
  std::string tmp_name = ".";
  tmp_name.append(path.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  const std::filesystem::path tmp = path.parent_path() / tmp_name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw InputError(path.string() + ": cannot write: " + ErrnoText());
  }
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = ErrnoText();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw InputError(path.string() + ": write failed: " + why);
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = ErrnoText();
    ::unlink(tmp.c_str());
    throw InputError(path.string() + ": write failed: " + why);
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view text) {
  WriteFileAtomically(
      path, std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

void EnsureWritableDirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw InputError(dir.string() + ": cannot create output folder: " +
                     (ec ? ec.message() : std::string("not a folder")));
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw InputError(dir.string() + ": output folder is not writable: " + ErrnoText());
  }
}

std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot be read");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace wf
