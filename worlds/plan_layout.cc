#include "worlds/plan_layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "common/error.h"
#include "worlds/plan_generator.h"

namespace worlds::plan_internal {

const char* LandmarkName(SpaceKind kind) {
  switch (kind) {
    case SpaceKind::kStairs: return "STAIRS";
    case SpaceKind::kElevator: return "ELEVATOR";
    case SpaceKind::kMen: return "MEN";
    case SpaceKind::kWomen: return "WOMEN";
    default: return nullptr;
  }
}

namespace {

double Uniform(std::mt19937& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
int UniformInt(std::mt19937& rng, int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
bool Chance(std::mt19937& rng, double p) { return Uniform(rng, 0.0, 1.0) < p; }

// One row of spaces along a corridor side. Coordinates are in the layout frame (pixels, y down) before
// the orientation transform. The strip spans [s0, s1] along its axis; only [f0, f1] faces the corridor
// (a corner room may reach past the corridor's end, behind a perpendicular strip).
struct Strip {
  bool along_x = true;
  int s0 = 0, s1 = 0, f0 = 0, f1 = 0;
  int d_wall = 0, d_far = 0;  // corridor-side wall line and far wall line (perpendicular coordinate)
  int segment = -1;           // the centre-line segment of its corridor
  bool reverse_numbering = false;
  std::vector<SpaceKind> reserved;  // landmark spaces or a vestibule, kept together as one block
  // Rooms are numbered in walking order within a group of strips (one side of a corridor split by a
  // blank stretch); -1: the strip is its own group. A group's index is that of its first strip.
  int numbering = -1;
};

struct SlotBounds {
  int min_w, max_w;
};

class Builder {
 public:
  Builder(const PlanGeneratorOptions& o, std::mt19937& rng) : o_(o), rng_(rng) {}

  int Px(double m) const { return static_cast<int>(std::lround(m / o_.scale_m_per_px)); }
  int OddPx(double m) const {
    const int n = static_cast<int>(std::lround((m / o_.scale_m_per_px - 1.0) / 2.0));
    return 2 * std::max(1, n) + 1;
  }

  Layout Build();

 private:
  struct Plan {  // one candidate geometry for a given free length
    std::vector<Strip> strips;
    std::vector<Box> legs;
    std::vector<KeyNode> key_nodes;
    std::vector<std::pair<int, int>> segments;
    struct EndExit {
      Eigen::Vector2i centre;
      Eigen::Vector2i out;  // unit, out of the building
      int span;             // corridor width at that end
      int segment;
    };
    std::vector<EndExit> end_exits;
    std::vector<Box> blanks;  // doorless spaces (kBlank)
  };

  Plan MakePlan(double free_m) const;
  std::vector<SlotBounds> Bounds(const Strip& s, int rooms) const;
  bool Feasible(const Strip& s, int rooms) const;
  std::vector<int> Partition(int total, const std::vector<SlotBounds>& bounds);
  DoorSpec RoomDoor(const Strip& s, int a, int b, SpaceKind kind);
  DoorOpening OpeningOf(SpaceKind kind) const;

  const PlanGeneratorOptions& o_;
  std::mt19937& rng_;
  // Drawn once per plan.
  double w_m_ = 2.0, tw_m_ = 4.6, q_ = 0.5, xm_frac_ = 0.5;
  double depth_m_[6] = {5, 5, 5, 5, 5, 5};
  double corner_depth_m_[2] = {5, 5};
  int group_strip_[2] = {0, 1};
  bool second_exit_ = false, third_exit_ = false;
  DoorOpening opening_ = DoorOpening::kIntoRoom;
  int interior_px_ = 3, exterior_px_ = 7;
};

Builder::Plan Builder::MakePlan(double f) const {
  Plan p;
  const int w = Px(w_m_);
  auto D = [&](int i) { return Px(depth_m_[i]); };
  auto C = [&](int i) { return Px(corner_depth_m_[i]); };
  auto node = [&](double x, double y, const char* kind) {
    p.key_nodes.push_back({{x, y}, kind});
    return static_cast<int>(p.key_nodes.size()) - 1;
  };
  const double hw = 0.5 * w;
  // Least frontage of strip i: room for the landmark spaces it receives (3 m each at least).
  auto need = [&](int i) {
    const int groups = (group_strip_[0] == i) + (group_strip_[1] == i);
    return Px(std::max(4.0, 6.5 * groups + 0.5));
  };
  if (o_.layout == "double" && o_.blank_corridor_m > 0) {
    // Rooms along [0, A] and [A + B, L + B]; along the stretch [A, A + B] a doorless space on each side.
    const int L = std::max(Px(f), Px(6.0)), B = Px(o_.blank_corridor_m);
    const int A = std::clamp(static_cast<int>(std::lround(xm_frac_ * L)), Px(3.0), L - Px(3.0)), E = L + B;
    p.legs.push_back({0, 0, E, w});
    p.segments.push_back({node(hw, hw, "hallway"), node(E - hw, hw, "hallway")});
    p.strips.push_back({true, 0, A, 0, A, 0, -D(0), 0, false, {}, 0});
    p.strips.push_back({true, 0, A, 0, A, w, w + D(1), 0, true, {}, 1});
    p.strips.push_back({true, A + B, E, A + B, E, 0, -D(0), 0, false, {}, 0});
    p.strips.push_back({true, A + B, E, A + B, E, w, w + D(1), 0, true, {}, 1});
    p.blanks = {{A, -D(0), A + B, 0}, {A, w, A + B, w + D(1)}};
    p.end_exits.push_back({{0, w / 2}, {-1, 0}, w, 0});
    if (second_exit_) p.end_exits.push_back({{E, w / 2}, {1, 0}, w, 0});
  } else if (o_.layout == "double") {
    const int L = std::max(Px(f), Px(6.0));
    p.legs.push_back({0, 0, L, w});
    p.segments.push_back({node(hw, hw, "hallway"), node(L - hw, hw, "hallway")});
    p.strips.push_back({true, 0, L, 0, L, 0, -D(0), 0, false, {}});
    // Odd/even or sequential numbering is decided by the caller through reverse_numbering.
    p.strips.push_back({true, 0, L, 0, L, w, w + D(1), 0, true, {}});
    p.end_exits.push_back({{0, w / 2}, {-1, 0}, w, 0});
    if (second_exit_) p.end_exits.push_back({{L, w / 2}, {1, 0}, w, 0});
  } else if (o_.layout == "L") {
    const int Lh = std::max({Px(q_ * f), w + need(3), need(0)});
    const int Lv = std::max({Px((1 - q_) * f), w + D(2) + need(2), need(1)});
    const int Dvr = C(0);
    p.legs.push_back({0, 0, Lh, w});
    p.legs.push_back({Lh - w, 0, Lh, Lv});
    const int eh = node(hw, hw, "hallway"), c = node(Lh - hw, hw, "corner"), ev = node(Lh - hw, Lv - hw, "hallway");
    p.segments = {{eh, c}, {c, ev}};
    p.strips.push_back({true, 0, Lh + Dvr, 0, Lh, 0, -D(0), 0, false, {}});         // outer H
    p.strips.push_back({false, 0, Lv, 0, Lv, Lh, Lh + Dvr, 1, false, {}});          // outer V
    p.strips.push_back({false, w + D(2), Lv, w + D(2), Lv, Lh - w, Lh - w - D(3), 1, true, {}});  // inner V
    p.strips.push_back({true, 0, Lh - w, 0, Lh - w, w, w + D(2), 0, true, {}});      // inner H
    p.end_exits.push_back({{0, w / 2}, {-1, 0}, w, 0});
    if (second_exit_) p.end_exits.push_back({{Lh - w / 2, Lv}, {0, 1}, w, 1});
  } else if (o_.layout == "T") {
    const int Dsl = D(3), Dsr = D(4);
    const int L = std::max({Px(q_ * f), Dsl + need(4) + Dsr + need(1) + w, need(0)});
    int xm = static_cast<int>(std::lround(xm_frac_ * L - 0.5 * w));
    xm = std::clamp(xm, Dsl + need(4), L - w - Dsr - need(1));
    const int Ls = std::max(Px((1 - q_) * f), D(1) + std::max(need(2), need(3)) + w);
    p.legs.push_back({0, 0, L, w});
    p.legs.push_back({xm, w, xm + w, w + Ls});
    const int el = node(hw, hw, "hallway"), j = node(xm + hw, hw, "junction"), er = node(L - hw, hw, "hallway"),
              es = node(xm + hw, w + Ls - hw, "hallway");
    p.segments = {{el, j}, {j, er}, {j, es}};
    p.strips.push_back({true, 0, L, 0, L, 0, -D(0), -1, false, {}});                       // top
    p.strips.push_back({true, xm + w, L, xm + w, L, w, w + D(1), 1, true, {}});            // bottom right
    p.strips.push_back({false, w + D(1), w + Ls, w + D(1), w + Ls, xm + w, xm + w + Dsr, 2, false, {}});
    p.strips.push_back({false, w + D(1), w + Ls, w + D(1), w + Ls, xm, xm - Dsl, 2, true, {}});
    p.strips.push_back({true, 0, xm, 0, xm, w, w + D(1), 0, true, {}});                    // bottom left
    p.end_exits.push_back({{0, w / 2}, {-1, 0}, w, 0});
    if (second_exit_) p.end_exits.push_back({{xm + w / 2, w + Ls}, {0, 1}, w, 2});
    if (third_exit_) p.end_exits.push_back({{L, w / 2}, {1, 0}, w, 1});
  } else {  // loop
    const int Cx = std::max(Px(f), Px(7.0));
    const int Dct = D(4), Dcb = D(5), Cy = Dct + Dcb;
    const int Dl = C(0), Dr = C(1);
    p.legs.push_back({-w, -w, Cx + w, 0});
    p.legs.push_back({Cx, -w, Cx + w, Cy + w});
    p.legs.push_back({-w, Cy, Cx + w, Cy + w});
    p.legs.push_back({-w, -w, 0, Cy + w});
    const int c0 = node(-hw, -hw, "corner"), c1 = node(Cx + hw, -hw, "corner"), c2 = node(Cx + hw, Cy + hw, "corner"),
              c3 = node(-hw, Cy + hw, "corner");
    p.segments = {{c0, c1}, {c1, c2}, {c2, c3}, {c3, c0}};
    p.strips.push_back({true, -w - Dl, Cx + w + Dr, -w, Cx + w, -w, -w - D(0), 0, false, {}});       // outer top
    p.strips.push_back({false, -w, Cy + w, -w, Cy + w, Cx + w, Cx + w + Dr, 1, false, {}});          // outer right
    p.strips.push_back({true, -w - Dl, Cx + w + Dr, -w, Cx + w, Cy + w, Cy + w + D(1), 2, true, {}});  // outer bottom
    p.strips.push_back({false, -w, Cy + w, -w, Cy + w, -w, -w - Dl, 3, true, {}});                   // outer left
    p.strips.push_back({true, 0, Cx, 0, Cx, 0, Dct, 0, false, {}});                                  // core top
    p.strips.push_back({true, 0, Cx, 0, Cx, Cy, Dct, 2, true, {}});                                  // core bottom
    p.strips[2].reserved.push_back(SpaceKind::kVestibule);
  }
  // Landmark groups (restrooms; stairs and elevator), each kept together in one strip.
  std::vector<SpaceKind> groups[2] = {{SpaceKind::kMen, SpaceKind::kWomen}, {SpaceKind::kStairs, SpaceKind::kElevator}};
  for (int g = 0; g < 2; ++g) {
    Strip& s = p.strips[group_strip_[g] % p.strips.size()];
    s.reserved.insert(s.reserved.end(), groups[g].begin(), groups[g].end());
  }
  return p;
}

std::vector<SlotBounds> Builder::Bounds(const Strip& s, int rooms) const {
  // Slots in order: rooms and one reserved block; corner rooms at the overhanging ends.
  std::vector<SlotBounds> b;
  for (SpaceKind k : s.reserved) {
    if (k == SpaceKind::kVestibule) {
      b.push_back({Px(2.6), Px(3.4)});
    } else {
      b.push_back({Px(3.0), Px(5.0)});
    }
  }
  for (int i = 0; i < rooms; ++i) b.push_back({Px(3.0), Px(8.0)});
  const int over_lo = s.f0 - s.s0, over_hi = s.s1 - s.f1;
  int corner = 0;
  for (int over : {over_lo, over_hi}) {
    if (over <= 0) continue;
    if (corner >= rooms) return {};
    const int min_w = over + Px(2.4);
    b[s.reserved.size() + corner] = {min_w, std::max(Px(8.0), min_w + Px(1.0))};
    ++corner;
  }
  return b;
}

bool Builder::Feasible(const Strip& s, int rooms) const {
  const std::vector<SlotBounds> b = Bounds(s, rooms);
  if (b.empty()) return false;
  long lo = 0, hi = 0;
  for (const SlotBounds& x : b) {
    lo += x.min_w;
    hi += x.max_w;
  }
  const long len = s.s1 - s.s0;
  return lo <= len && len <= hi;
}

std::vector<int> Builder::Partition(int total, const std::vector<SlotBounds>& bounds) {
  const size_t n = bounds.size();
  std::vector<double> w(n), r(n);
  double extra = total;
  for (size_t i = 0; i < n; ++i) {
    w[i] = bounds[i].min_w;
    extra -= bounds[i].min_w;
    r[i] = Uniform(rng_, 0.15, 1.0);
  }
  // Distribute the extra length by random weights; slots that hit their maximum pass the rest on.
  std::vector<bool> full(n, false);
  for (size_t iter = 0; iter <= n && extra > 1e-9; ++iter) {
    double rs = 0;
    for (size_t i = 0; i < n; ++i) rs += full[i] ? 0.0 : r[i];
    if (rs <= 0) break;
    double left = 0;
    for (size_t i = 0; i < n; ++i) {
      if (full[i]) continue;
      w[i] += extra * r[i] / rs;
      if (w[i] > bounds[i].max_w) {
        left += w[i] - bounds[i].max_w;
        w[i] = bounds[i].max_w;
        full[i] = true;
      }
    }
    extra = left;
  }
  std::vector<int> out(n);
  double acc = 0;
  int prev = 0;
  for (size_t i = 0; i < n; ++i) {
    acc += w[i];
    const int pos = i + 1 == n ? total : static_cast<int>(std::lround(acc));
    out[i] = pos - prev;
    prev = pos;
  }
  return out;
}

DoorSpec Builder::RoomDoor(const Strip& s, int a, int b, SpaceKind kind) {
  DoorSpec d;
  const int fa = std::max(a, s.f0), fb = std::min(b, s.f1);
  const int margin = interior_px_ / 2 + Px(0.25);
  const int avail = fb - fa - 2 * margin;
  int width;
  if (kind == SpaceKind::kRoom && b - a >= Px(5.5) && avail >= Px(2.0) && Chance(rng_, 0.3)) {
    d.double_leaf = true;
    width = Px(Uniform(rng_, 1.6, 1.8));
  } else {
    width = Px(kind == SpaceKind::kRoom ? Uniform(rng_, 0.9, 1.0) : 1.0);
  }
  width = std::min(width, avail);
  WF_DEMAND(width > 0);
  int g0;
  bool hinge_low;
  if (Chance(rng_, 0.65)) {  // near one end of the room, hinge usually against the side wall
    const int offset = std::min(Px(Uniform(rng_, 0.1, 0.5)), avail - width);
    const bool low = Chance(rng_, 0.5);
    g0 = low ? fa + margin + offset : fb - margin - offset - width;
    hinge_low = Chance(rng_, 0.75) ? low : !low;
  } else {
    g0 = (fa + fb) / 2 - width / 2;
    hinge_low = Chance(rng_, 0.5);
  }
  const int g1 = g0 + width;
  const int hinge = hinge_low ? g0 : g1, latch = hinge_low ? g1 : g0;
  const int sign = s.d_far > s.d_wall ? 1 : -1;
  if (s.along_x) {
    d.hinge = {hinge, s.d_wall};
    d.latch = {latch, s.d_wall};
    d.into = {0, sign};
  } else {
    d.hinge = {s.d_wall, hinge};
    d.latch = {s.d_wall, latch};
    d.into = {sign, 0};
  }
  d.opening = OpeningOf(kind);
  d.segment = s.segment;
  d.thickness_px = interior_px_;
  return d;
}

DoorOpening Builder::OpeningOf(SpaceKind kind) const {
  return kind == SpaceKind::kElevator                              ? DoorOpening::kSliding
         : (kind == SpaceKind::kMen || kind == SpaceKind::kWomen) ? DoorOpening::kIntoRoom
                                                                   : opening_;
}

Box StripSlotBox(const Strip& s, int a, int b) {
  const int d0 = std::min(s.d_wall, s.d_far), d1 = std::max(s.d_wall, s.d_far);
  return s.along_x ? Box{a, d0, b, d1} : Box{d0, a, d1, b};
}

Layout Builder::Build() {
  const bool solid = o_.wall_style == "solid";
  interior_px_ = OddPx(solid ? 0.15 : 0.25);
  exterior_px_ = OddPx(solid ? 0.3 : 0.4);
  w_m_ = Uniform(rng_, 1.8, 2.5);
  tw_m_ = Uniform(rng_, 4.0, 5.2);
  q_ = Uniform(rng_, 0.4, 0.6);
  xm_frac_ = Uniform(rng_, 0.35, 0.65);
  for (double& d : depth_m_) d = Uniform(rng_, 4.0, 7.0);
  for (double& d : corner_depth_m_) d = Uniform(rng_, 4.0, 5.5);
  if (o_.layout == "loop") {
    depth_m_[4] = Uniform(rng_, 4.0, 6.0);
    depth_m_[5] = Uniform(rng_, 4.0, 6.0);
  }
  if (o_.symmetric) depth_m_[1] = depth_m_[0];  // the far side as deep as the near one
  const int n_strips = o_.layout == "double" ? 2 : o_.layout == "L" ? 4 : o_.layout == "T" ? 5 : 6;
  for (int& g : group_strip_) g = o_.layout == "loop" ? UniformInt(rng_, 4, 5) : UniformInt(rng_, 0, n_strips - 1);
  if (o_.layout == "loop" && group_strip_[0] == group_strip_[1]) group_strip_[1] = 9 - group_strip_[0];
  second_exit_ = Chance(rng_, 0.55);
  third_exit_ = Chance(rng_, 0.3);
  if (o_.symmetric) {  // restrooms on one side, stairs and elevator opposite; an EXIT at both ends
    group_strip_[0] = 0, group_strip_[1] = 1;
    second_exit_ = true;
  }
  opening_ = Chance(rng_, 0.65) ? DoorOpening::kIntoRoom : DoorOpening::kIntoCorridor;
  const bool odd_even = o_.layout == "double" && Chance(rng_, 0.5);
  const int start_number = Chance(rng_, 0.7) ? 1 : UniformInt(rng_, 1, std::max(1, std::min(20, 100 - o_.rooms * (odd_even ? 2 : 1) - 2)));

  // Find a free length at which the requested room count fits every strip's width limits.
  const int N = o_.rooms;
  double f;
  if (o_.layout == "double") {
    f = (N + 4) * tw_m_ / 2.0;
  } else if (o_.layout == "loop") {
    f = std::max(7.0, ((N + 5) * tw_m_ - 4 * w_m_ - 2 * (10.0 + 2 * w_m_) - 20.0) / 4.0);
  } else {
    f = (N + 4) * tw_m_ / 2.0;
  }
  Plan plan;
  std::vector<int> counts;
  for (int iter = 0;; ++iter) {
    WF_DEMAND(iter < 400);
    if (iter % 40 == 39) {
      // Small floors on a branching layout may not fit deep strips: make them shallower and retry.
      for (double& d : depth_m_) d = 4.0 + 0.5 * (d - 4.0);
      for (double& d : corner_depth_m_) d = 4.0 + 0.5 * (d - 4.0);
    }
    plan = MakePlan(f);
    int lo = 0, hi = 0;
    std::vector<int> kmin, kmax;
    bool ok = true;
    for (const Strip& s : plan.strips) {
      int a = -1, b = -1;
      for (int k = 0; k <= N; ++k) {
        if (Feasible(s, k)) {
          if (a < 0) a = k;
          b = k;
        }
      }
      if (a < 0) ok = false;
      kmin.push_back(a);
      kmax.push_back(b);
      lo += a;
      hi += b;
    }
    if (!ok || hi < N) {
      f *= 1.04;
      continue;
    }
    if (lo > N) {
      f /= 1.04;
      continue;
    }
    if (o_.symmetric) {  // half the rooms on each side (the two strips are alike)
      const int half = N / 2;
      if (half > kmax[0] || half > kmax[1]) {
        f *= 1.04;
        continue;
      }
      if (half < kmin[0] || half < kmin[1]) {
        f /= 1.04;
        continue;
      }
      counts = {half, half};
      if (Feasible(plan.strips[0], half) && Feasible(plan.strips[1], half)) break;
      f *= 1.02;
      continue;
    }
    // Proportional start, then add or remove rooms where the average width is largest or smallest.
    counts.assign(plan.strips.size(), 0);
    int sum = 0;
    auto free_len = [&](size_t i) {
      const Strip& s = plan.strips[i];
      return (s.s1 - s.s0) - static_cast<double>(s.reserved.size()) * Px(4.0);
    };
    for (size_t i = 0; i < counts.size(); ++i) {
      counts[i] = std::clamp(static_cast<int>(free_len(i) / Px(tw_m_)), kmin[i], kmax[i]);
      sum += counts[i];
    }
    while (sum != N) {
      int best = -1;
      double best_v = 0;
      for (size_t i = 0; i < counts.size(); ++i) {
        if (sum < N && counts[i] < kmax[i]) {
          const double v = free_len(i) / (counts[i] + 1);
          if (best < 0 || v > best_v) best = static_cast<int>(i), best_v = v;
        } else if (sum > N && counts[i] > kmin[i]) {
          const double v = free_len(i) / counts[i];
          if (best < 0 || v < best_v) best = static_cast<int>(i), best_v = v;
        }
      }
      WF_DEMAND(best >= 0);
      counts[best] += sum < N ? 1 : -1;
      sum += sum < N ? 1 : -1;
    }
    // Infeasible single strips are possible in principle (feasible k not contiguous); check.
    bool all = true;
    for (size_t i = 0; i < counts.size(); ++i) all = all && Feasible(plan.strips[i], counts[i]);
    if (all) break;
    f *= 1.02;
  }

  // Fill strips: slot order, widths, doors, labels in walking order.
  Layout out;
  out.scale_m_per_px = o_.scale_m_per_px;
  out.interior_px = interior_px_;
  out.exterior_px = exterior_px_;
  out.corridors = plan.legs;
  out.key_nodes = plan.key_nodes;
  out.segments = plan.segments;
  struct Placed {
    int space;
    int strip;
    int along;  // slot start, for numbering order
  };
  std::vector<std::vector<Placed>> rooms_by_strip(plan.strips.size());  // by numbering group
  // Symmetric: strip 1 is strip 0 turned half round about the corridor's centre (slot widths in reverse
  // order, the reserved block opposite, each door the turned copy of the one opposite).
  int sym_pos = 0;
  std::vector<int> sym_widths;
  std::vector<DoorSpec> sym_doors;
  const Box hall = plan.legs.front();
  const auto half_turn = [&](const Eigen::Vector2i& p) {
    return Eigen::Vector2i(hall.x0 + hall.x1 - p.x(), hall.y0 + hall.y1 - p.y());
  };
  const auto turned = [&](const DoorSpec& d) {
    DoorSpec t = d;
    t.hinge = half_turn(d.hinge);
    t.latch = half_turn(d.latch);
    t.into = -d.into;
    return t;
  };
  for (size_t si = 0; si < plan.strips.size(); ++si) {
    const Strip& s = plan.strips[si];
    const int k = counts[si];
    const bool mirrored = o_.symmetric && si == 1;
    std::vector<SlotBounds> bounds = Bounds(s, k);
    // Reorder: reserved block inserted at a random room position, never at an overhanging end.
    const int r = static_cast<int>(s.reserved.size());
    const bool over_lo = s.f0 > s.s0, over_hi = s.s1 > s.f1;
    const int lo_pos = over_lo ? 1 : 0, hi_pos = over_hi ? k - 1 : k;
    const int pos = mirrored ? k - sym_pos : r > 0 ? UniformInt(rng_, lo_pos, std::max(lo_pos, hi_pos)) : 0;
    if (o_.symmetric && si == 0) sym_pos = pos;
    std::vector<SpaceKind> kinds;
    std::vector<SlotBounds> ordered;
    // Room bounds: the corner slots are the first (low end) and next (high end) after the reserved ones.
    std::vector<SlotBounds> room_b(bounds.begin() + r, bounds.end());
    SlotBounds lo_corner = room_b.empty() ? SlotBounds{} : room_b[0];
    SlotBounds hi_corner = room_b.empty() ? SlotBounds{} : room_b[over_lo ? std::min<int>(1, k - 1) : 0];
    std::vector<SlotBounds> rooms_ordered(k, SlotBounds{Px(3.0), Px(8.0)});
    if (over_lo && k > 0) rooms_ordered[0] = lo_corner;
    if (over_hi && k > 0) rooms_ordered[k - 1] = hi_corner;
    for (int i = 0; i <= k; ++i) {
      if (i == pos) {
        for (int j = 0; j < r; ++j) {
          kinds.push_back(s.reserved[j]);
          ordered.push_back(bounds[j]);
        }
      }
      if (i < k) {
        kinds.push_back(SpaceKind::kRoom);
        ordered.push_back(rooms_ordered[i]);
      }
    }
    const std::vector<int> widths =
        mirrored ? std::vector<int>(sym_widths.rbegin(), sym_widths.rend()) : Partition(s.s1 - s.s0, ordered);
    if (o_.symmetric && si == 0) sym_widths = widths;
    int a = s.s0;
    for (size_t i = 0; i < kinds.size(); ++i) {
      const int b = a + widths[i];
      Space space;
      space.kind = kinds[i];
      space.box = StripSlotBox(s, a, b);
      const int space_index = static_cast<int>(out.spaces.size());
      if (kinds[i] == SpaceKind::kVestibule) {
        // An open passage to an exit door in the far (exterior) wall.
        DoorSpec d;
        const int margin = interior_px_ / 2 + Px(0.25);
        const int avail = b - a - 2 * margin;
        const int width = std::min(avail, Px(Uniform(rng_, 1.6, 1.8)));
        d.double_leaf = true;
        const int g0 = (a + b) / 2 - width / 2, g1 = g0 + width;
        const int sign = s.d_far > s.d_wall ? 1 : -1;
        d.hinge = s.along_x ? Eigen::Vector2i(g0, s.d_far) : Eigen::Vector2i(s.d_far, g0);
        d.latch = s.along_x ? Eigen::Vector2i(g1, s.d_far) : Eigen::Vector2i(s.d_far, g1);
        d.into = s.along_x ? Eigen::Vector2i(0, sign) : Eigen::Vector2i(sign, 0);
        d.opening = DoorOpening::kIntoRoom;
        d.space = space_index;
        d.exit = true;
        d.segment = s.segment;
        d.thickness_px = exterior_px_;
        space.door = static_cast<int>(out.doors.size());
        out.doors.push_back(d);
        out.corridors.push_back(space.box);
      } else {
        DoorSpec d = mirrored ? turned(sym_doors[kinds.size() - 1 - i]) : RoomDoor(s, a, b, kinds[i]);
        if (mirrored) d.opening = OpeningOf(kinds[i]);  // a room opposite a room, a landmark opposite one
        if (o_.symmetric && si == 0) sym_doors.push_back(d);
        d.space = space_index;
        space.door = static_cast<int>(out.doors.size());
        out.doors.push_back(d);
        const int group = s.numbering < 0 ? static_cast<int>(si) : s.numbering;
        if (kinds[i] == SpaceKind::kRoom) rooms_by_strip[group].push_back({space_index, static_cast<int>(si), a});
      }
      out.spaces.push_back(space);
      a = b;
    }
  }
  for (const Box& b : plan.blanks) out.spaces.push_back({SpaceKind::kBlank, b, "", -1});
  const size_t first_exit = out.doors.size();
  for (const Plan::EndExit& e : plan.end_exits) {
    if (o_.symmetric && out.doors.size() > first_exit) {  // the far end's exit: the near one turned
      out.doors.push_back(turned(out.doors[first_exit]));
      continue;
    }
    DoorSpec d;
    const int span = e.span - interior_px_ - Px(0.3);
    int width;
    if (span >= Px(1.6)) {
      d.double_leaf = true;
      width = std::min(span, Px(Uniform(rng_, 1.6, 1.8)));
    } else {
      width = std::min(span, Px(1.0));
    }
    const Eigen::Vector2i along(e.out.y() != 0 ? 1 : 0, e.out.x() != 0 ? 1 : 0);
    const Eigen::Vector2i g0 = e.centre - along * (width / 2);
    d.hinge = g0;
    d.latch = g0 + along * width;
    d.into = e.out;
    d.opening = DoorOpening::kIntoRoom;
    d.exit = true;
    d.segment = e.segment;
    d.thickness_px = exterior_px_;
    out.doors.push_back(d);
  }

  // Room numbers in walking order: either all the way round, or odd on one side and even on the other.
  int next = start_number;
  for (size_t si = 0; si < rooms_by_strip.size(); ++si) {
    auto& list = rooms_by_strip[si];
    std::sort(list.begin(), list.end(), [&](const Placed& x, const Placed& y) {
      return plan.strips[si].reverse_numbering && !odd_even ? x.along > y.along : x.along < y.along;
    });
    if (odd_even) next = start_number + static_cast<int>(si);
    for (const Placed& pl : list) {
      out.spaces[pl.space].label = std::to_string(o_.floor * 100 + next);
      next += odd_even ? 2 : 1;
    }
  }
  for (const Space& s : out.spaces) WF_DEMAND(s.kind != SpaceKind::kRoom || !s.label.empty());

  // Orientation: one of the 8 axis-aligned rotations/mirrors, then a margin around the building.
  const int rot = UniformInt(rng_, 0, 3);
  const bool mirror = Chance(rng_, 0.5);
  Eigen::Matrix2i M;
  M << 1, 0, 0, 1;
  Eigen::Matrix2i R;
  R << 0, -1, 1, 0;
  for (int i = 0; i < rot; ++i) M = R * M;
  if (mirror) {
    Eigen::Matrix2i F;
    F << -1, 0, 0, 1;
    M = F * M;
  }
  auto tp = [&](const Eigen::Vector2i& p) -> Eigen::Vector2i { return M * p; };
  auto tbox = [&](const Box& b) {
    const Eigen::Vector2i p = tp({b.x0, b.y0}), q = tp({b.x1, b.y1});
    return Box{std::min(p.x(), q.x()), std::min(p.y(), q.y()), std::max(p.x(), q.x()), std::max(p.y(), q.y())};
  };
  for (Space& s : out.spaces) s.box = tbox(s.box);
  for (Box& b : out.corridors) b = tbox(b);
  for (DoorSpec& d : out.doors) {
    d.hinge = tp(d.hinge);
    d.latch = tp(d.latch);
    d.into = tp(d.into);
  }
  for (KeyNode& n : out.key_nodes) n.px = (M.cast<double>() * n.px).eval();
  int minx = INT32_MAX, miny = INT32_MAX, maxx = INT32_MIN, maxy = INT32_MIN;
  auto grow = [&](const Box& b) {
    minx = std::min(minx, b.x0), miny = std::min(miny, b.y0), maxx = std::max(maxx, b.x1), maxy = std::max(maxy, b.y1);
  };
  for (const Space& s : out.spaces) grow(s.box);
  for (const Box& b : out.corridors) grow(b);
  const int margin = Px(3.5);
  const Eigen::Vector2i shift(margin - minx, margin - miny);
  auto sbox = [&](Box& b) { b.x0 += shift.x(), b.x1 += shift.x(), b.y0 += shift.y(), b.y1 += shift.y(); };
  for (Space& s : out.spaces) sbox(s.box);
  for (Box& b : out.corridors) sbox(b);
  for (DoorSpec& d : out.doors) d.hinge += shift, d.latch += shift;
  for (KeyNode& n : out.key_nodes) n.px += shift.cast<double>();
  out.width = maxx - minx + 2 * margin + 1;
  out.height = maxy - miny + 2 * margin + 1;
  return out;
}

// Which cell a point lies in: -1 outside the building, 0 open (corridor, vestibule), i+1 closed space i.
int CellAt(const Layout& l, const Eigen::Vector2d& p) {
  for (size_t i = 0; i < l.spaces.size(); ++i) {
    if (l.spaces[i].kind != SpaceKind::kVestibule && l.spaces[i].box.Contains(p)) return static_cast<int>(i) + 1;
  }
  for (const Box& b : l.corridors) {
    if (b.Contains(p)) return 0;
  }
  return -1;
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            Eigen::Vector2d* foot) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  *foot = a + t * ab;
  return (p - *foot).norm();
}

}  // namespace

Layout MakeLayout(const PlanGeneratorOptions& options, std::mt19937& rng) { return Builder(options, rng).Build(); }

std::vector<WallSegment> ComputeWalls(const Layout& l) {
  // Collect box edges per line (horizontal: key y, interval in x; vertical: key x, interval in y).
  std::map<int, std::vector<std::pair<int, int>>> lines[2];
  auto add_box = [&](const Box& b) {
    lines[0][b.y0].push_back({b.x0, b.x1});
    lines[0][b.y1].push_back({b.x0, b.x1});
    lines[1][b.x0].push_back({b.y0, b.y1});
    lines[1][b.x1].push_back({b.y0, b.y1});
  };
  for (const Space& s : l.spaces) add_box(s.box);
  for (const Box& b : l.corridors) add_box(b);

  std::vector<WallSegment> walls;
  for (int orient = 0; orient < 2; ++orient) {
    for (auto& [c, intervals] : lines[orient]) {
      std::vector<int> cuts;
      for (auto [a, b] : intervals) cuts.push_back(a), cuts.push_back(b);
      // Door gaps on this line.
      std::vector<std::pair<int, int>> gaps;
      for (const DoorSpec& d : l.doors) {
        const bool horizontal = d.hinge.y() == d.latch.y();
        if ((orient == 0) != horizontal) continue;
        if ((orient == 0 ? d.hinge.y() : d.hinge.x()) != c) continue;
        const int g0 = orient == 0 ? d.hinge.x() : d.hinge.y(), g1 = orient == 0 ? d.latch.x() : d.latch.y();
        gaps.push_back({std::min(g0, g1), std::max(g0, g1)});
        cuts.push_back(g0), cuts.push_back(g1);
      }
      std::sort(cuts.begin(), cuts.end());
      cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
      auto pt = [&](double along, double across) {
        return orient == 0 ? Eigen::Vector2d(along, across) : Eigen::Vector2d(across, along);
      };
      // Pieces between cuts: wall class 0 none, 1 interior, 2 exterior, 3 door gap.
      struct Run {
        int a, b, cls;
      };
      std::vector<Run> runs;
      for (size_t i = 0; i + 1 < cuts.size(); ++i) {
        const int a = cuts[i], b = cuts[i + 1];
        const double mid = 0.5 * (a + b);
        bool covered = false;
        for (auto [x, y] : intervals) covered = covered || (x <= a && b <= y);
        int cls = 0;
        if (covered) {
          const int c1 = CellAt(l, pt(mid, c - 0.5)), c2 = CellAt(l, pt(mid, c + 0.5));
          if (c1 != c2 && !(c1 == 0 && c2 == 0)) cls = (c1 < 0 || c2 < 0) ? 2 : 1;
        }
        bool gap = false;
        for (auto [x, y] : gaps) gap = gap || (x <= a && b <= y);
        if (gap) {
          WF_DEMAND(cls != 0);  // a door must sit in a wall
          cls = 3;
        }
        if (!runs.empty() && runs.back().b == a && runs.back().cls == cls) {
          runs.back().b = b;
        } else {
          runs.push_back({a, b, cls});
        }
      }
      for (size_t i = 0; i < runs.size(); ++i) {
        const Run& r = runs[i];
        if (r.cls != 1 && r.cls != 2) continue;
        const int t = r.cls == 2 ? l.exterior_px : l.interior_px;
        const bool gap_before = i > 0 && runs[i - 1].cls == 3 && runs[i - 1].b == r.a;
        const bool gap_after = i + 1 < runs.size() && runs[i + 1].cls == 3 && runs[i + 1].a == r.b;
        const double a = r.a - (gap_before ? 0.0 : 0.5 * t), b = r.b + (gap_after ? 0.0 : 0.5 * t);
        walls.push_back({pt(a, c), pt(b, c), static_cast<double>(t)});
      }
    }
  }
  return walls;
}

void FillTruthGeometry(const Layout& l, PlanTruth& t) {
  t.image_width = l.width;
  t.image_height = l.height;
  t.scale_m_per_px = l.scale_m_per_px;
  t.walls = ComputeWalls(l);
  const double anchor_px = 0.7 / l.scale_m_per_px;

  // Graph: key nodes, then per door an anchor node joined to its foot on a centre-line segment.
  t.graph_nodes.clear();
  t.graph_edges.clear();
  for (const KeyNode& k : l.key_nodes) {
    t.graph_nodes.push_back({static_cast<int>(t.graph_nodes.size()), k.kind, "", k.px});
  }
  std::vector<std::vector<int>> on_segment(l.segments.size());
  for (size_t s = 0; s < l.segments.size(); ++s) on_segment[s] = {l.segments[s].first, l.segments[s].second};
  auto add_node = [&](const std::string& kind, const std::string& label, const Eigen::Vector2d& px) {
    t.graph_nodes.push_back({static_cast<int>(t.graph_nodes.size()), kind, label, px});
    return static_cast<int>(t.graph_nodes.size()) - 1;
  };

  t.doors.clear();
  t.rooms.clear();
  for (size_t i = 0; i < l.doors.size(); ++i) {
    const DoorSpec& d = l.doors[i];
    Door door;
    door.id = static_cast<int>(i);
    door.hinge_px = d.hinge.cast<double>();
    door.latch_px = d.latch.cast<double>();
    door.width_px = (door.latch_px - door.hinge_px).norm();
    door.double_leaf = d.double_leaf;
    door.opening = d.opening;
    const Eigen::Vector2d n = d.into.cast<double>();
    const Eigen::Vector2d left(n.y(), -n.x());  // the viewer's left in image coordinates (v down)
    door.swing = (door.hinge_px - door.latch_px).dot(left) > 0 ? SwingSide::kLeft : SwingSide::kRight;
    if (d.double_leaf && door.swing == SwingSide::kRight) {
      std::swap(door.hinge_px, door.latch_px);
      door.swing = SwingSide::kLeft;
    }
    const Space* space = d.space >= 0 ? &l.spaces[d.space] : nullptr;
    if (space && space->kind == SpaceKind::kRoom) door.room = space->label;
    door.anchor_px = 0.5 * (door.hinge_px + door.latch_px) - n * anchor_px;
    t.doors.push_back(door);

    int seg = d.segment;
    Eigen::Vector2d foot;
    if (seg < 0) {
      double best = 1e18;
      for (size_t s = 0; s < l.segments.size(); ++s) {
        Eigen::Vector2d f;
        const double dist = PointSegmentDistance(door.anchor_px, l.key_nodes[l.segments[s].first].px,
                                                 l.key_nodes[l.segments[s].second].px, &f);
        if (dist < best - 1e-9) best = dist, seg = static_cast<int>(s);
      }
    }
    PointSegmentDistance(door.anchor_px, l.key_nodes[l.segments[seg].first].px,
                         l.key_nodes[l.segments[seg].second].px, &foot);
    int foot_id = -1;
    for (int id : on_segment[seg]) {
      if ((t.graph_nodes[id].px - foot).norm() < 1.0) foot_id = id;
    }
    if (foot_id < 0) {
      foot_id = add_node("hallway", "", foot);
      on_segment[seg].push_back(foot_id);
    }
    std::string kind = "anchor", label = door.room;
    if (d.exit) {
      kind = "landmark", label = "EXIT";
    } else if (space && space->kind != SpaceKind::kRoom) {
      kind = "landmark", label = LandmarkName(space->kind);
    }
    const int anchor_id = add_node(kind, label, door.anchor_px);
    t.graph_edges.push_back({anchor_id, foot_id, (door.anchor_px - t.graph_nodes[foot_id].px).norm()});
  }
  // Chain each segment's nodes in order along it.
  for (size_t s = 0; s < l.segments.size(); ++s) {
    const Eigen::Vector2d a = l.key_nodes[l.segments[s].first].px, b = l.key_nodes[l.segments[s].second].px;
    std::vector<int>& ids = on_segment[s];
    std::sort(ids.begin(), ids.end(), [&](int x, int y) {
      return (t.graph_nodes[x].px - a).dot(b - a) < (t.graph_nodes[y].px - a).dot(b - a);
    });
    for (size_t i = 0; i + 1 < ids.size(); ++i) {
      t.graph_edges.push_back({ids[i], ids[i + 1], (t.graph_nodes[ids[i]].px - t.graph_nodes[ids[i + 1]].px).norm()});
    }
  }

  for (const Space& s : l.spaces) {
    if (s.kind != SpaceKind::kRoom) continue;
    Room r;
    r.label = s.label;
    r.polygon_px = {{double(s.box.x0), double(s.box.y0)},
                    {double(s.box.x1), double(s.box.y0)},
                    {double(s.box.x1), double(s.box.y1)},
                    {double(s.box.x0), double(s.box.y1)}};
    r.label_px = s.box.Centre();
    r.door_id = s.door;
    t.rooms.push_back(r);
  }
  t.corridors.clear();
  for (const Box& b : l.corridors) {
    t.corridors.push_back({{double(b.x0), double(b.y0)},
                           {double(b.x1), double(b.y0)},
                           {double(b.x1), double(b.y1)},
                           {double(b.x0), double(b.y1)}});
  }
}

}  // namespace worlds::plan_internal
