#include "tests/worlds/world_probe.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "tests/support/test_support.h"

namespace wftest {

double Ray(const mjModel& m, mjData& d, const Eigen::Vector3d& from, const Eigen::Vector3d& dir,
           const mjtByte* groups) {
  int geom = -1;
  const mjtNum p[3] = {from.x(), from.y(), from.z()};
  const Eigen::Vector3d u = dir.normalized();
  const mjtNum v[3] = {u.x(), u.y(), u.z()};
  return mj_ray(&m, &d, p, v, groups, 1, -1, &geom);
}

namespace {

bool InsideBox(const mjModel& m, const mjData& d, int g, const Eigen::Vector3d& p) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = d.geom_xmat[9 * g + 3 * r + c];
  const Eigen::Vector3d local = R.transpose() * (p - Eigen::Vector3d(d.geom_xpos + 3 * g));
  for (int k = 0; k < 3; ++k) {
    if (std::abs(local[k]) > m.geom_size[3 * g + k]) return false;
  }
  return true;
}

}  // namespace

bool InsideAnyWall(const mjModel& m, const mjData& d, const Eigen::Vector3d& p) {
  for (int g = 0; g < m.ngeom; ++g) {
    if (m.geom_type[g] == mjGEOM_BOX && m.geom_contype[g] && InsideBox(m, d, g, p)) return true;
  }
  return false;
}

CapsuleProbe::CapsuleProbe(const std::filesystem::path& world_xml) {
  std::string xml = ReadFile(world_xml);
  const std::string probe =
      "<body name=\"probe\" pos=\"0 0 1\"><freejoint/><geom name=\"probe\" type=\"capsule\" "
      "size=\"0.25 0.45\" contype=\"1\" conaffinity=\"1\"/></body>\n  </worldbody>";
  xml.replace(xml.rfind("</worldbody>"), 12, probe);
  m_ = sim::LoadModelFromString(xml, world_xml.parent_path());
  d_ = sim::MakeData(*m_);
}

int CapsuleProbe::Hits(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int steps = std::max(1, static_cast<int>((b - a).norm() / 0.02));
  int hits = 0;
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
    d_->qpos[0] = p.x();
    d_->qpos[1] = p.y();
    d_->qpos[2] = 1.0;
    d_->qpos[3] = 1;
    d_->qpos[4] = d_->qpos[5] = d_->qpos[6] = 0;
    mj_forward(m_.get(), d_.get());
    if (d_->ncon > 0) ++hits;
  }
  return hits;
}

int CapsuleHits(const std::filesystem::path& world_xml, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return CapsuleProbe(world_xml).Hits(a, b);
}

namespace {

// The wall rectangle in metres: centre, unit axis, half length, half thickness.
struct Rect {
  Eigen::Vector2d c, u;
  double hl, ht;
};

Rect WallRect(const worlds::PlanTruth& t, const worlds::WallSegment& w, double grow) {
  const Eigen::Vector2d a = t.PixelToWorld(w.p0_px), b = t.PixelToWorld(w.p1_px);
  return {(a + b) / 2, (b - a).normalized(), (b - a).norm() / 2 + grow,
          w.thickness_px * t.scale_m_per_px / 2 + grow};
}

}  // namespace

double TruthRay(const worlds::PlanTruth& truth, const Eigen::Vector2d& from, const Eigen::Vector2d& dir_in,
                double grow_m) {
  const Eigen::Vector2d dir = dir_in.normalized();
  double best = -1;
  for (const worlds::WallSegment& w : truth.walls) {
    const Rect r = WallRect(truth, w, grow_m);
    if (r.hl <= 0 || r.ht <= 0) continue;
    const Eigen::Vector2d v(-r.u.y(), r.u.x());
    const Eigen::Vector2d o = from - r.c;
    // Slabs along u and v.
    double t0 = -1e300, t1 = 1e300;
    bool miss = false;
    for (const auto& [axis, half] : {std::pair{r.u, r.hl}, std::pair{v, r.ht}}) {
      const double p = o.dot(axis), q = dir.dot(axis);
      if (std::abs(q) < 1e-12) {
        if (std::abs(p) > half) miss = true;
        continue;
      }
      double a = (-half - p) / q, b = (half - p) / q;
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (miss || t1 < std::max(t0, 0.0)) continue;
    const double hit = std::max(t0, 0.0);
    if (best < 0 || hit < best) best = hit;
  }
  return best;
}

bool InsideTruthWall(const worlds::PlanTruth& truth, const Eigen::Vector2d& p, double grow_m) {
  for (const worlds::WallSegment& w : truth.walls) {
    const Rect r = WallRect(truth, w, grow_m);
    const Eigen::Vector2d o = p - r.c;
    if (std::abs(o.dot(r.u)) <= r.hl && std::abs(o.x() * -r.u.y() + o.y() * r.u.x()) <= r.ht) return true;
  }
  return false;
}

}  // namespace wftest
