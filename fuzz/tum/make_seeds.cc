// Writes the seed corpus for tum_fuzz: lists, trajectories and intrinsics as TumWriter writes them,
// typical broken lines, and, when the shared TUM fr1/xyz folder is given and present, its own list,
// association, ground-truth and estimate files (copied into DIR, which is a build folder: the
// shared files never enter the repository). Usage: make_seeds DIR [TUM_LOG_DIR]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sensors/trajectory.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s DIR [TUM_LOG_DIR]\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  fs::remove_all(dir);
  fs::create_directories(dir);
  int n = 0;
  auto write = [&](const std::string& text) {
    std::ofstream(dir / ("seed_" + std::to_string(n++)), std::ios::binary) << text;
  };

  // A list and a trajectory of 8 frames at 30 Hz, as this project writes them.
  sensors::Trajectory traj;
  std::string list = "# color images\n# written by wayfinder\n# timestamp filename\n";
  for (int i = 0; i < 8; ++i) {
    const sensors::Timestamp t(1'305'031'102'175'304'000LL + i * 33'333'333LL);
    const std::string s = sensors::FormatTumTimestamp(t);
    list += s + " rgb/" + s + ".png\n";
    sensors::StampedPose p;
    p.t = t;
    p.T_world_camera.linear() =
        Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(0.2, 1, 0.3).normalized()).matrix();
    p.T_world_camera.translation() = Eigen::Vector3d(0.1 * i, -0.2, 1.5 + 0.01 * i);
    traj.push_back(p);
  }
  write(list);
  write(sensors::FormatTumTrajectory(traj, "ground truth trajectory (wayfinder)"));
  write("# width height fx fy cx cy\n640 480 525 525 319.5 239.5\n");
  // Broken ones: the failures the readers name.
  write("1305031102.175304 rgb/a.png\n1305031102.175304 rgb/b.png\n");  // not increasing
  write("1305031102.1753041234 rgb/a.png\n");                           // 10 fractional digits
  write("13e5 rgb/a.png\n");
  write("1305031102.175304 rgb/a.png extra\n");
  write("1305031102.175304 1 2 3 0 0 0 2\n");  // not a unit quaternion
  write("1305031102.175304 1 2 3 0 0 0\n");    // 7 numbers
  write("1305031102.175304 nan 2 3 0 0 0 1\r\n");
  write("0 0 0 0 0 0 0 1\n1.000000001 1 1 1 0.7071068 0 0 0.7071068\n");
  write("640 480 0 525 319.5 239.5\n");
  write("99999999999.999999999 x\n");

  if (argc == 3) {
    const fs::path log = argv[2];
    if (!fs::is_directory(log)) {
      std::printf("make_seeds: %s absent: generated seeds only\n", log.c_str());
    } else {
      for (const char* f : {"rgb.txt", "depth.txt", "associations.txt", "groundtruth.txt"}) {
        if (fs::exists(log / f)) fs::copy_file(log / f, dir / (std::string("shared_") + f));
      }
      if (fs::is_directory(log / "estimates_from_evo")) {
        for (const auto& e : fs::directory_iterator(log / "estimates_from_evo")) {
          fs::copy_file(e.path(), dir / ("shared_estimate_" + e.path().filename().string()));
        }
      }
    }
  }
  std::printf("make_seeds: %d generated seeds in %s\n", n, dir.c_str());
  return 0;
}
