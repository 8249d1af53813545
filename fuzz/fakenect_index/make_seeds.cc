// Writes the seed corpus for fakenect_index_fuzz: an INDEX.txt and a wayfinder_camera.txt as
// FakenectWriter writes them, typical broken lines, and, when the shared Kinect recording is given
// and present, its INDEX.txt and the untouched full index (copied into DIR, a build folder: the
// shared files never enter the repository). Usage: make_seeds DIR [FAKENECT_RECORDING_DIR]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s DIR [FAKENECT_RECORDING_DIR]\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  fs::remove_all(dir);
  fs::create_directories(dir);
  int n = 0;
  auto write = [&](const std::string& text) {
    std::ofstream(dir / ("seed_" + std::to_string(n++)), std::ios::binary) << text;
  };
  write(
      "r-1700000000.000000-0.ppm\nd-1700000000.000000-0.pgm\na-1700000000.000000-0.dump\n"
      "r-1700000000.033333-2000000.ppm\nd-1700000000.033333-2000000.pgm\n"
      "a-1700000000.033333-2000000.dump\n");
  write("r-1513096835.217482-2321038574.ppm\r\nd-1513096835.219278-2320228015.pgm\r\n");
  write("# written by wayfinder: depth registered to RGB\n640 480 525 525 319.5 239.5\n");
  // Broken ones: the failures the reader names.
  write("r-1700000000.5-1.ppm\nd-1700000000.4-1.pgm\n");  // time goes backwards
  write("x-1700000000.000000-0.ppm\n");
  write("r-1700000000.000000-4294967296.ppm\n");  // ticks beyond 32 bits
  write("r-1700000000.000000-99999999999999999999.ppm\n");
  write("r-1700000000.000000.ppm\n");
  write("r-17e8-0.ppm\n");
  write("640 480 0 525 319.5 239.5\n");
  if (argc == 3) {
    const fs::path rec = argv[2];
    if (!fs::is_directory(rec)) {
      std::printf("make_seeds: %s absent: generated seeds only\n", rec.c_str());
    } else {
      if (fs::exists(rec / "session" / "INDEX.txt")) {
        fs::copy_file(rec / "session" / "INDEX.txt", dir / "shared_INDEX.txt");
      }
      if (fs::exists(rec / "INDEX.full_original.txt")) {
        fs::copy_file(rec / "INDEX.full_original.txt", dir / "shared_INDEX.full_original.txt");
      }
    }
  }
  std::printf("make_seeds: %d generated seeds in %s\n", n, dir.c_str());
  return 0;
}
