// Writes the seed corpus for tum_fuzz: lists, trajectories and intrinsics as TumWriter writes them,
// typical broken lines, and, when the shared TUM fr1/xyz folder is given and present, its own list,
// association, ground-truth and estimate files (copied into DIR, which is a build folder: the
// shared files never enter the repository). Usage: make_seeds DIR [TUM_LOG_DIR]
#include <filesystem>
#include <string>

#include "fuzz/seed_writer.h"
#include "sensors/trajectory.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  fuzz::SeedWriter seeds(argc, argv, "TUM_LOG_DIR");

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
  seeds.Write(list);
  seeds.Write(sensors::FormatTumTrajectory(traj, "ground truth trajectory (wayfinder)"));
  seeds.Write("# width height fx fy cx cy\n640 480 525 525 319.5 239.5\n");
  // Broken ones: the failures the readers name.
  seeds.Write("1305031102.175304 rgb/a.png\n1305031102.175304 rgb/b.png\n");  // not increasing
  seeds.Write("1305031102.1753041234 rgb/a.png\n");                           // 10 fractional digits
  seeds.Write("13e5 rgb/a.png\n");
  seeds.Write("1305031102.175304 rgb/a.png extra\n");
  seeds.Write("1305031102.175304 1 2 3 0 0 0 2\n");  // not a unit quaternion
  seeds.Write("1305031102.175304 1 2 3 0 0 0\n");    // 7 numbers
  seeds.Write("1305031102.175304 nan 2 3 0 0 0 1\r\n");
  seeds.Write("0 0 0 0 0 0 0 1\n1.000000001 1 1 1 0.7071068 0 0 0.7071068\n");
  seeds.Write("640 480 0 525 319.5 239.5\n");
  seeds.Write("99999999999.999999999 x\n");

  if (const auto& log = seeds.data_dir()) {
    for (const char* f : {"rgb.txt", "depth.txt", "associations.txt", "groundtruth.txt"}) {
      if (fs::exists(*log / f)) fs::copy_file(*log / f, seeds.dir() / (std::string("shared_") + f));
    }
    if (fs::is_directory(*log / "estimates_from_evo")) {
      for (const auto& e : fs::directory_iterator(*log / "estimates_from_evo")) {
        fs::copy_file(e.path(), seeds.dir() / ("shared_estimate_" + e.path().filename().string()));
      }
    }
  }
  return seeds.Finish();
}
