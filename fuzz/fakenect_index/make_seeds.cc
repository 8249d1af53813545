// Writes the seed corpus for fakenect_index_fuzz: an INDEX.txt and a wayfinder_camera.txt as
// FakenectWriter writes them, typical broken lines, and, when the shared Kinect recording is given
// and present, its INDEX.txt and the untouched full index (copied into DIR, a build folder: the
// shared files never enter the repository). Usage: make_seeds DIR [FAKENECT_RECORDING_DIR]
#include <filesystem>

#include "fuzz/seed_writer.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv, "FAKENECT_RECORDING_DIR");
  seeds.Write(
      "r-1700000000.000000-0.ppm\nd-1700000000.000000-0.pgm\na-1700000000.000000-0.dump\n"
      "r-1700000000.033333-2000000.ppm\nd-1700000000.033333-2000000.pgm\n"
      "a-1700000000.033333-2000000.dump\n");
  seeds.Write("r-1513096835.217482-2321038574.ppm\r\nd-1513096835.219278-2320228015.pgm\r\n");
  seeds.Write("# written by wayfinder: depth registered to RGB\n640 480 525 525 319.5 239.5\n");
  // Broken ones: the failures the reader names.
  seeds.Write("r-1700000000.5-1.ppm\nd-1700000000.4-1.pgm\n");  // time goes backwards
  seeds.Write("x-1700000000.000000-0.ppm\n");
  seeds.Write("r-1700000000.000000-4294967296.ppm\n");  // ticks beyond 32 bits
  seeds.Write("r-1700000000.000000-99999999999999999999.ppm\n");
  seeds.Write("r-1700000000.000000.ppm\n");
  seeds.Write("r-17e8-0.ppm\n");
  seeds.Write("640 480 0 525 319.5 239.5\n");
  if (const auto& rec = seeds.data_dir()) {
    if (fs::exists(*rec / "session" / "INDEX.txt")) {
      fs::copy_file(*rec / "session" / "INDEX.txt", seeds.dir() / "shared_INDEX.txt");
    }
    if (fs::exists(*rec / "INDEX.full_original.txt")) {
      fs::copy_file(*rec / "INDEX.full_original.txt", seeds.dir() / "shared_INDEX.full_original.txt");
    }
  }
  return seeds.Finish();
}
