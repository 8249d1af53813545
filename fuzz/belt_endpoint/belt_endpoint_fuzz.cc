// libFuzzer target for the belt's two text inputs from outside: the ADDR:PORT endpoint parser
// (protocol::ParseEndpoint, --listen and --connect) and the secret-file reader
// (protocol::ReadSecretFile, --secret-file). Every input goes to both.
//
// Properties checked besides "no crash, no UB, no exception but wf::InputError" (ASan, UBSan):
//  - an accepted endpoint is a dotted IPv4 address and a port; it prints (ToString) to text that
//    parses back to the same endpoint; is_loopback() is "first octet 127";
//  - every refusal is one line that names the field, as the command line prints it;
//  - a secret file (written with mode 600 to a temporary file) reads back as its bytes less one
//    trailing "\n" or "\r\n", and is accepted exactly when that leaves at least kMinSecretBytes.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "belt_model/belt_auth.h"
#include "belt_model/belt_protocol.h"
#include "common/error.h"
#include "fuzz/fuzz_check.h"

namespace {

using belt_model::protocol::Endpoint;
using belt_model::protocol::kMinSecretBytes;
using belt_model::protocol::ParseEndpoint;
using belt_model::protocol::ReadSecretFile;

using fuzz::Check;

bool OneLine(const std::string& message) { return message.find_first_of("\n\r") == std::string::npos; }

void CheckEndpoint(std::string_view text) {
  Endpoint e;
  try {
    e = ParseEndpoint(text, "fuzz.listen");
  } catch (const wf::InputError& err) {
    const std::string message = err.what();
    Check(OneLine(message), "endpoint error is one line");
    Check(message.rfind("fuzz.listen = ", 0) == 0, "endpoint error names the field");
    return;
  }
  unsigned octets[4];
  char tail = 0;
  Check(std::sscanf(e.address.c_str(), "%u.%u.%u.%u%c", &octets[0], &octets[1], &octets[2],
                    &octets[3], &tail) == 4,
        "accepted address is a dotted quad");
  for (unsigned o : octets) Check(o <= 255, "octets in [0, 255]");
  Check(e.is_loopback() == (octets[0] == 127), "loopback is 127.0.0.0/8");
  const Endpoint again = ParseEndpoint(e.ToString(), "fuzz.listen");
  Check(again.address == e.address && again.port == e.port, "ToString parses back");
}

// The temporary secret file, created once per process with mode 600 and kept open; removed at exit.
// Rewritten in place (pwrite, then ftruncate to the new size): truncating to zero first makes ext4
// flush on close: 354 runs/s instead of about 12,000 here.
struct SecretFile {
  std::string path;
  int fd = -1;
};

const SecretFile& TheSecretFile() {
  static const SecretFile file = [] {
    const char* dir = std::getenv("TMPDIR");
    SecretFile f;
    f.path = std::string(dir && *dir ? dir : "/tmp") + "/belt_endpoint_fuzz_XXXXXX";
    f.fd = ::mkstemp(f.path.data());
    Check(f.fd >= 0, "mkstemp");
    Check(::fchmod(f.fd, 0600) == 0, "chmod 600");
    std::atexit([] { ::unlink(TheSecretFile().path.c_str()); });
    return f;
  }();
  return file;
}

void CheckSecretFile(std::string_view bytes) {
  const SecretFile& file = TheSecretFile();
  const std::string& path = file.path;
  Check(::pwrite(file.fd, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size()),
        "write the temporary secret file");
  Check(::ftruncate(file.fd, static_cast<off_t>(bytes.size())) == 0, "truncate it");

  std::string_view want = bytes;
  if (want.ends_with("\r\n")) {
    want.remove_suffix(2);
  } else if (want.ends_with('\n')) {
    want.remove_suffix(1);
  }
  try {
    const std::string secret = ReadSecretFile(path);
    Check(secret == want, "secret is the file less one trailing newline");
    Check(secret.size() >= kMinSecretBytes, "accepted secret is long enough");
  } catch (const wf::InputError& err) {
    const std::string message = err.what();
    Check(OneLine(message), "secret error is one line");
    Check(message.find(path) != std::string::npos, "secret error names the file");
    Check(want.size() < kMinSecretBytes, "a long enough secret is accepted");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  CheckEndpoint(text);
  CheckSecretFile(text);
  return 0;
}
