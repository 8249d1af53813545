#include "navstack/localization/plan_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <opencv2/imgproc.hpp>

#include "belt_model/belt_geometry.h"
#include "common/check_option.h"
#include "common/error.h"

namespace navstack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr long kMaxCells = 1L << 24;

void Check(bool ok, const std::string& prefix, const std::string& field, double value,
           const std::string& rule) {
  wf::CheckOption(ok, prefix + "." + field, value, rule);
}

using belt_model::WrapAngle;
using wf::Num;

}  // namespace

void PlanGridOptions::Validate() const {
  Check(cell_size_m > 0.005 && cell_size_m <= 1, "plan_grid", "cell_size_m", cell_size_m,
        "must be in (0.005, 1]");
  Check(sigma_m > 0 && sigma_m <= 5, "plan_grid", "sigma_m", sigma_m, "must be in (0, 5]");
}

void PlanMatcherOptions::Validate() const {
  const std::string p = "plan_matcher";
  Check(branch_and_bound_depth >= 0 && branch_and_bound_depth <= 12, p, "branch_and_bound_depth",
        branch_and_bound_depth, "must be in [0, 12]");
  Check(angular_step_rad == 0 || (angular_step_rad > 0 && angular_step_rad <= 0.5), p,
        "angular_step_rad", angular_step_rad, "must be 0 (from the scan's range) or in (0, 0.5]");
  Check(max_range_m > 0 && max_range_m <= 100, p, "max_range_m", max_range_m,
        "must be in (0, 100]");
  Check(mode_separation_m > 0 && std::isfinite(mode_separation_m), p, "mode_separation_m",
        mode_separation_m, "must be > 0");
  Check(mode_separation_rad > 0 && std::isfinite(mode_separation_rad), p, "mode_separation_rad",
        mode_separation_rad, "must be > 0");
  Check(spread_cells >= 0 && spread_cells <= 20, p, "spread_cells", spread_cells,
        "must be in [0, 20]");
  Check(spread_steps >= 0 && spread_steps <= 20, p, "spread_steps", spread_steps,
        "must be in [0, 20]");
  Check(spread_score_drop >= 0 && spread_score_drop <= 1, p, "spread_score_drop", spread_score_drop,
        "must be in [0, 1]");
}

// ---------------------------------------------------------------------------------------------
// PlanGrid: distance transform in plan pixels, the smallest distance per cell, Gaussian falloff.

PlanGrid::PlanGrid(const cv::Mat& wall_mask, double m_per_px, const PlanGridOptions& options)
    : options_(options) {
  options_.Validate();
  if (wall_mask.empty()) throw wf::InputError("plan_grid: the wall mask is empty");
  if (wall_mask.type() != CV_8UC1) {
    throw wf::InputError("plan_grid: the wall mask has " + std::to_string(wall_mask.channels()) +
                         " channel(s) of depth " + std::to_string(wall_mask.depth()) +
                         ": must be CV_8UC1 (nonzero = wall)");
  }
  Check(std::isfinite(m_per_px) && m_per_px > 0, "plan_grid", "m_per_px", m_per_px, "must be > 0");
  if (cv::countNonZero(wall_mask) == 0) {
    throw wf::InputError("plan_grid: the wall mask has no wall pixel: must mark the walls nonzero");
  }
  const int W = wall_mask.cols, H = wall_mask.rows;
  const double c = options_.cell_size_m;
  const double cols_d = std::ceil(W * m_per_px / c), rows_d = std::ceil(H * m_per_px / c);
  if (cols_d * rows_d > static_cast<double>(kMaxCells)) {
    throw wf::InputError("plan_grid: " + Num(cols_d) + " x " + Num(rows_d) + " cells of " + Num(c) +
                         " m: must be at most 2^24 cells (a coarser cell_size_m)");
  }
  cols_ = std::max(1, static_cast<int>(cols_d));
  rows_ = std::max(1, static_cast<int>(rows_d));
  origin_m_ = Eigen::Vector2d(-0.5 * m_per_px, -0.5 * m_per_px);

  cv::Mat free = (wall_mask == 0);
  cv::Mat dist_px;  // CV_32F: distance of each pixel centre to the nearest wall pixel's
  cv::distanceTransform(free, dist_px, cv::DIST_L2, cv::DIST_MASK_PRECISE);

  // Smallest distance of the pixels whose centres fall in each cell; a cell no pixel centre falls
  // in (pixels larger than cells) takes the pixel under its centre.
  constexpr float kUnset = std::numeric_limits<float>::infinity();
  std::vector<float> d_m(static_cast<size_t>(cols_) * rows_, kUnset);
  const double px_per_cell = m_per_px / c;
  for (int v = 0; v < H; ++v) {
    const float* row = dist_px.ptr<float>(v);
    const int iy = std::min(rows_ - 1, static_cast<int>((H - 1 - v + 0.5) * px_per_cell));
    float* out = &d_m[static_cast<size_t>(iy) * cols_];
    for (int u = 0; u < W; ++u) {
      const int ix = std::min(cols_ - 1, static_cast<int>((u + 0.5) * px_per_cell));
      out[ix] = std::min(out[ix], static_cast<float>(row[u] * m_per_px));
    }
  }
  cells_.resize(d_m.size());
  const double inv_two_sigma2 = 1.0 / (2 * options_.sigma_m * options_.sigma_m);
  for (int iy = 0; iy < rows_; ++iy) {
    for (int ix = 0; ix < cols_; ++ix) {
      float& d = d_m[static_cast<size_t>(iy) * cols_ + ix];
      if (d == kUnset) {
        const Eigen::Vector2d centre = CellCentre(ix, iy);
        const int u = std::clamp(static_cast<int>(std::lround(centre.x() / m_per_px)), 0, W - 1);
        const int v =
            std::clamp(H - 1 - static_cast<int>(std::lround(centre.y() / m_per_px)), 0, H - 1);
        d = static_cast<float>(dist_px.at<float>(v, u) * m_per_px);
      }
      const double l = std::exp(-static_cast<double>(d) * d * inv_two_sigma2);
      cells_[static_cast<size_t>(iy) * cols_ + ix] =
          static_cast<uint16_t>(std::lround(l * kMaxValue));
    }
  }
}

Eigen::Vector2i PlanGrid::CellOf(const Eigen::Vector2d& xy_m) const {
  const Eigen::Vector2d q = (xy_m - origin_m_) / options_.cell_size_m;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
}

Eigen::Vector2d PlanGrid::CellCentre(int ix, int iy) const {
  return origin_m_ + options_.cell_size_m * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

uint16_t PlanGrid::Value(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= cols_ || iy >= rows_) return 0;
  return cells_[static_cast<size_t>(iy) * cols_ + ix];
}

double PlanGrid::Likelihood(int ix, int iy) const {
  return static_cast<double>(Value(ix, iy)) / kMaxValue;
}

// ---------------------------------------------------------------------------------------------
// Max-pooled levels. Level d stores cell (ix, iy) at (ix + pad, iy + pad), pad = 2^d - 1, so that
// every window start from -pad on is held; the window [s, s + 2^d) is the union of the windows of
// level d - 1 starting at s and s + 2^(d-1), which sit at stored columns px - h and px there.

PlanMatcher::PlanMatcher(PlanGrid grid, const PlanMatcherOptions& options)
    : grid_(std::move(grid)), options_(options) {
  options_.Validate();
  levels_.resize(options_.branch_and_bound_depth + 1);
  Level& base = levels_[0];
  base.pad = 0;
  base.cols = grid_.cols();
  base.rows = grid_.rows();
  base.cells.resize(static_cast<size_t>(base.cols) * base.rows);
  for (int iy = 0; iy < base.rows; ++iy) {
    for (int ix = 0; ix < base.cols; ++ix) {
      base.cells[static_cast<size_t>(iy) * base.cols + ix] = grid_.Value(ix, iy);
    }
  }
  std::vector<uint16_t> half;  // the x pass: level d's columns, level d-1's rows
  for (int d = 1; d <= options_.branch_and_bound_depth; ++d) {
    const Level& prev = levels_[d - 1];
    Level& lv = levels_[d];
    const int h = 1 << (d - 1);
    lv.pad = (1 << d) - 1;
    lv.cols = grid_.cols() + lv.pad;
    lv.rows = grid_.rows() + lv.pad;
    half.assign(static_cast<size_t>(lv.cols) * prev.rows, 0);
    for (int y = 0; y < prev.rows; ++y) {
      const uint16_t* in = &prev.cells[static_cast<size_t>(y) * prev.cols];
      uint16_t* out = &half[static_cast<size_t>(y) * lv.cols];
      for (int x = 0; x < lv.cols; ++x) {
        const uint16_t a = x - h >= 0 && x - h < prev.cols ? in[x - h] : 0;
        const uint16_t b = x < prev.cols ? in[x] : 0;
        out[x] = std::max(a, b);
      }
    }
    lv.cells.assign(static_cast<size_t>(lv.cols) * lv.rows, 0);
    for (int y = 0; y < lv.rows; ++y) {
      uint16_t* out = &lv.cells[static_cast<size_t>(y) * lv.cols];
      const uint16_t* a =
          y - h >= 0 && y - h < prev.rows ? &half[static_cast<size_t>(y - h) * lv.cols] : nullptr;
      const uint16_t* b = y < prev.rows ? &half[static_cast<size_t>(y) * lv.cols] : nullptr;
      for (int x = 0; x < lv.cols; ++x) {
        out[x] = std::max(a ? a[x] : uint16_t{0}, b ? b[x] : uint16_t{0});
      }
    }
  }
}

uint16_t PlanMatcher::MaxPooled(int depth, int ix, int iy) const {
  WF_DEMAND(depth >= 0 && depth < static_cast<int>(levels_.size()));
  const Level& lv = levels_[depth];
  const int x = ix + lv.pad, y = iy + lv.pad;
  if (x < 0 || y < 0 || x >= lv.cols || y >= lv.rows) return 0;
  return lv.cells[static_cast<size_t>(y) * lv.cols + x];
}

// ---------------------------------------------------------------------------------------------
// The search.

namespace {

void ValidateScan(const PlanScan& scan) {
  if (scan.points_m.empty()) {
    throw wf::InputError("plan_match.scan.points_m: empty: must hold at least one point");
  }
  for (size_t i = 0; i < scan.points_m.size(); ++i) {
    if (!scan.points_m[i].allFinite()) {
      throw wf::InputError("plan_match.scan.points_m[" + std::to_string(i) + "] = (" +
                           Num(scan.points_m[i].x()) + ", " + Num(scan.points_m[i].y()) +
                           "): must be finite");
    }
  }
  if (scan.weights.empty()) return;
  if (scan.weights.size() != scan.points_m.size()) {
    throw wf::InputError("plan_match.scan.weights: " + std::to_string(scan.weights.size()) +
                         " weights for " + std::to_string(scan.points_m.size()) +
                         " points: must be empty or one per point");
  }
  double sum = 0;
  for (size_t i = 0; i < scan.weights.size(); ++i) {
    Check(std::isfinite(scan.weights[i]) && scan.weights[i] >= 0, "plan_match.scan",
          "weights[" + std::to_string(i) + "]", scan.weights[i], "must be finite and >= 0");
    sum += scan.weights[i];
  }
  Check(sum > 0, "plan_match.scan", "weights (sum)", sum, "must be > 0");
}

struct Candidate {
  int k = 0, ox = 0, oy = 0;
  double score = 0;
  long r2 = 0;  // ox^2 + oy^2: cells from the prior, squared
  int dk = 0;   // |k - centre|: steps from the prior heading
};

// The order of leaves: higher score first; among equal scores the one nearest the prior (a view
// along a featureless corridor, or a plan of thin lines, ties many poses exactly), then the
// smallest turn, then the smallest (rotation, y, x). A total order, so that branch and bound and
// exhaustive search pick the same leaf.
bool Better(const Candidate& a, const Candidate& b) {
  if (a.score != b.score) return a.score > b.score;
  if (a.r2 != b.r2) return a.r2 < b.r2;
  if (a.dk != b.dk) return a.dk < b.dk;
  if (a.k != b.k) return a.k < b.k;
  if (a.oy != b.oy) return a.oy < b.oy;
  return a.ox < b.ox;
}

// Smallest |v| over [lo, hi].
long MinAbs(int lo, int hi) { return lo > 0 ? lo : (hi < 0 ? -hi : 0); }

}  // namespace

struct PlanMatcher::Search {
  const PlanMatcher& m;
  const PlanScan& scan;
  Pose2 prior;
  double min_score = 0;
  int num_modes = 1;
  int k_centre = 0, rotations = 0;
  double step = 0;
  bool full_circle = false;
  int min_ox = 0, max_ox = 0, min_oy = 0, max_oy = 0;
  double norm = 1;                       // 1 / (kMaxValue * sum of weights)
  std::vector<std::vector<int>> xs, ys;  // per rotation: cells of the scan placed at the prior
  std::vector<Candidate> modes;
  long scored = 0;

  Search(const PlanMatcher& matcher, const PlanScan& s) : m(matcher), scan(s) {
    double weight_sum = static_cast<double>(s.points_m.size());
    if (!s.weights.empty()) {
      weight_sum = 0;
      for (double w : s.weights) weight_sum += w;
    }
    norm = 1.0 / (static_cast<double>(PlanGrid::kMaxValue) * weight_sum);
  }

  // Bins the scan at rotation theta about the prior position.
  void Bin(double theta, std::vector<int>* bx, std::vector<int>* by) const {
    const double c = std::cos(theta), sn = std::sin(theta);
    const double inv_cell = 1.0 / m.grid_.cell_size_m();
    const Eigen::Vector2d o = m.grid_.origin_m();
    bx->resize(scan.points_m.size());
    by->resize(scan.points_m.size());
    for (size_t i = 0; i < scan.points_m.size(); ++i) {
      const Eigen::Vector2d& q = scan.points_m[i];
      const double x = prior.x_m + c * q.x() - sn * q.y();
      const double y = prior.y_m + sn * q.x() + c * q.y();
      (*bx)[i] = static_cast<int>(std::floor((x - o.x()) * inv_cell));
      (*by)[i] = static_cast<int>(std::floor((y - o.y()) * inv_cell));
    }
  }

  double ScoreCells(const std::vector<int>& bx, const std::vector<int>& by, int depth, int ox,
                    int oy) const {
    const Level& lv = m.levels_[depth];
    const int dx = ox + lv.pad, dy = oy + lv.pad;
    const unsigned cols = lv.cols, rows = lv.rows;
    const uint16_t* cells = lv.cells.data();
    const size_t n = bx.size();
    if (scan.weights.empty()) {
      uint64_t sum = 0;
      for (size_t i = 0; i < n; ++i) {
        const unsigned x = static_cast<unsigned>(bx[i] + dx), y = static_cast<unsigned>(by[i] + dy);
        if (x < cols && y < rows) sum += cells[static_cast<size_t>(y) * cols + x];
      }
      return static_cast<double>(sum) * norm;
    }
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      const unsigned x = static_cast<unsigned>(bx[i] + dx), y = static_cast<unsigned>(by[i] + dy);
      if (x < cols && y < rows) sum += scan.weights[i] * cells[static_cast<size_t>(y) * cols + x];
    }
    return sum * norm;
  }

  double ScoreAt(int depth, int k, int ox, int oy) {
    ++scored;
    return ScoreCells(xs[k], ys[k], depth, ox, oy);
  }
  Candidate Make(int depth, int k, int ox, int oy) {
    return {k,
            ox,
            oy,
            ScoreAt(depth, k, ox, oy),
            static_cast<long>(ox) * ox + static_cast<long>(oy) * oy,
            std::abs(k - k_centre)};
  }

  double Theta(int k) const { return WrapAngle(prior.theta_rad + (k - k_centre) * step); }
  Pose2 PoseOf(const Candidate& c) const {
    const double cell = m.grid_.cell_size_m();
    return {prior.x_m + c.ox * cell, prior.y_m + c.oy * cell, Theta(c.k)};
  }

  bool Distinct(const Candidate& a, const Candidate& b) const {
    const Pose2 pa = PoseOf(a), pb = PoseOf(b);
    return std::hypot(pa.x_m - pb.x_m, pa.y_m - pb.y_m) > m.options_.mode_separation_m ||
           std::abs(WrapAngle(pa.theta_rad - pb.theta_rad)) > m.options_.mode_separation_rad;
  }

  // Whether no leaf under `c` (depth `depth`, covering offsets [ox, ox + 2^depth) clipped to the
  // window) can enter the modes: its bound is below the last kept mode's score (or min_score while
  // fewer are kept), or equal to it with every leaf under it later in the order.
  bool Pruned(const Candidate& c, int depth) const {
    if (static_cast<int>(modes.size()) < num_modes) return c.score < min_score;
    const Candidate& last = modes.back();
    if (c.score != last.score) return c.score < last.score;
    const int w = (1 << depth) - 1;
    const long mx = MinAbs(c.ox, std::min(c.ox + w, max_ox)),
               my = MinAbs(c.oy, std::min(c.oy + w, max_oy));
    const long r2 = mx * mx + my * my;
    if (r2 != last.r2) return r2 > last.r2;
    if (c.dk != last.dk) return c.dk > last.dk;
    return depth == 0 && !Better(c, last);
  }

  // A leaf: kept when it is among the num_modes best distinct leaves so far.
  void Offer(const Candidate& c) {
    if (c.score < min_score) return;
    if (static_cast<int>(modes.size()) == num_modes && !Better(c, modes.back())) return;
    for (const Candidate& k : modes) {
      if (!Distinct(k, c) && Better(k, c)) return;  // a better pose of the same mode is held
    }
    modes.erase(std::remove_if(modes.begin(), modes.end(),
                               [&](const Candidate& k) { return !Distinct(k, c); }),
                modes.end());
    modes.insert(std::upper_bound(modes.begin(), modes.end(), c, Better), c);
    if (static_cast<int>(modes.size()) > num_modes) modes.pop_back();
  }

  // Searches [first, last), all of depth `depth`, best first.
  void Descend(Candidate* first, Candidate* last, int depth) {
    std::sort(first, last, Better);
    for (const Candidate* c = first; c != last; ++c) {
      if (Pruned(*c, depth)) {
        // Sorted by score: once below the bound, every later one is too.
        if (static_cast<int>(modes.size()) < num_modes || c->score < modes.back().score) break;
        continue;
      }
      if (depth == 0) {
        Offer(*c);
        continue;
      }
      const int h = 1 << (depth - 1);
      Candidate children[4];
      int n = 0;
      for (int dx : {0, h}) {
        if (c->ox + dx > max_ox) continue;
        for (int dy : {0, h}) {
          if (c->oy + dy > max_oy) continue;
          children[n++] = Make(depth - 1, c->k, c->ox + dx, c->oy + dy);
        }
      }
      Descend(children, children + n, depth - 1);
    }
  }
};

PlanMatch PlanMatcher::Run(const PlanScan& scan, const Pose2& prior_in, const SearchWindow& window,
                           double min_score, int num_modes, bool global, bool exhaustive) const {
  ValidateScan(scan);
  Check(std::isfinite(min_score) && min_score >= 0 && min_score <= 1, "plan_match", "min_score",
        min_score, "must be in [0, 1]");
  Check(num_modes >= 1 && num_modes <= 16, "plan_match", "num_modes", num_modes,
        "must be in [1, 16]");
  if (!global) {
    Check(std::isfinite(prior_in.x_m), "plan_match", "prior.x_m", prior_in.x_m, "must be finite");
    Check(std::isfinite(prior_in.y_m), "plan_match", "prior.y_m", prior_in.y_m, "must be finite");
    Check(std::isfinite(prior_in.theta_rad), "plan_match", "prior.theta_rad", prior_in.theta_rad,
          "must be finite");
    Check(std::isfinite(window.linear_m) && window.linear_m >= 0 && window.linear_m <= 1000,
          "plan_match", "window.linear_m", window.linear_m, "must be in [0, 1000]");
    Check(window.angular_rad >= 0 && window.angular_rad <= kPi, "plan_match", "window.angular_rad",
          window.angular_rad, "must be in [0, pi]");
  }
  const double cell = grid_.cell_size_m();
  Search s(*this, scan);
  s.min_score = min_score;
  s.num_modes = num_modes;

  // Rotations.
  // The range of the points that count (weight > 0), within [cell, max_range_m].
  double range = cell;
  for (size_t i = 0; i < scan.points_m.size(); ++i) {
    if (scan.weights.empty() || scan.weights[i] > 0)
      range = std::max(range, scan.points_m[i].norm());
  }
  range = std::min(range, std::max(cell, options_.max_range_m));
  double step = options_.angular_step_rad > 0
                    ? options_.angular_step_rad
                    : std::acos(1.0 - cell * cell / (2.0 * range * range));
  s.full_circle = global || window.angular_rad >= kPi;
  if (s.full_circle) {
    s.rotations = static_cast<int>(std::ceil(2 * kPi / step));
    step = 2 * kPi / s.rotations;
    s.k_centre = s.rotations / 2;
  } else {
    const int n = static_cast<int>(std::ceil(window.angular_rad / step - 1e-9));
    s.rotations = 2 * n + 1;
    s.k_centre = n;
  }
  s.step = step;

  // Translations: integer cell offsets from the prior.
  if (global) {
    const int cx = grid_.cols() / 2, cy = grid_.rows() / 2;
    const Eigen::Vector2d centre = grid_.CellCentre(cx, cy);
    s.prior = {centre.x(), centre.y(), 0.0};
    s.min_ox = -cx;
    s.max_ox = grid_.cols() - 1 - cx;
    s.min_oy = -cy;
    s.max_oy = grid_.rows() - 1 - cy;
  } else {
    s.prior = prior_in;
    const int n = static_cast<int>(std::ceil(window.linear_m / cell - 1e-9));
    s.min_ox = s.min_oy = -n;
    s.max_ox = s.max_oy = n;
  }
  const int nx = s.max_ox - s.min_ox + 1, ny = s.max_oy - s.min_oy + 1;

  s.xs.resize(s.rotations);
  s.ys.resize(s.rotations);
  for (int k = 0; k < s.rotations; ++k) s.Bin(s.Theta(k), &s.xs[k], &s.ys[k]);

  PlanMatch out;
  out.angular_step_rad = step;
  out.rotations = s.rotations;
  out.candidates_total = static_cast<long>(s.rotations) * nx * ny;

  if (exhaustive) {
    out.depth = 0;
    for (int k = 0; k < s.rotations; ++k) {
      for (int oy = s.min_oy; oy <= s.max_oy; ++oy) {
        for (int ox = s.min_ox; ox <= s.max_ox; ++ox) {
          s.Offer(s.Make(0, k, ox, oy));
        }
      }
    }
  } else {
    // The coarsest depth needed to cover the window with one candidate a side, at most the option.
    int depth = 0;
    while (depth < options_.branch_and_bound_depth && (1 << depth) < std::max(nx, ny)) ++depth;
    out.depth = depth;
    const int stride = 1 << depth;
    std::vector<Candidate> coarse;
    coarse.reserve(static_cast<size_t>(s.rotations) * ((nx + stride - 1) / stride) *
                   ((ny + stride - 1) / stride));
    for (int k = 0; k < s.rotations; ++k) {
      for (int oy = s.min_oy; oy <= s.max_oy; oy += stride) {
        for (int ox = s.min_ox; ox <= s.max_ox; ox += stride) {
          coarse.push_back(s.Make(depth, k, ox, oy));
        }
      }
    }
    s.Descend(coarse.data(), coarse.data() + coarse.size(), depth);
  }
  out.candidates_scored = s.scored;
  if (s.modes.empty()) {
    out.pose = global ? s.prior : prior_in;
    return out;
  }
  out.found = true;
  for (const Candidate& c : s.modes) out.modes.push_back({s.PoseOf(c), c.score});
  out.pose = out.modes[0].pose;
  out.score = out.modes[0].score;
  out.runner_up_score = out.modes.size() > 1 ? out.modes[1].score : 0.0;

  // Spread: the poses near the best that score within spread_score_drop of it.
  const Candidate best = s.modes[0];
  const long before = s.scored;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
  long count = 0;
  for (int dk = -options_.spread_steps; dk <= options_.spread_steps; ++dk) {
    int k = best.k + dk;
    if (s.full_circle) {
      k = ((k % s.rotations) + s.rotations) % s.rotations;
    } else if (k < 0 || k >= s.rotations) {
      continue;
    }
    for (int dy = -options_.spread_cells; dy <= options_.spread_cells; ++dy) {
      for (int dx = -options_.spread_cells; dx <= options_.spread_cells; ++dx) {
        const double score = s.ScoreAt(0, k, best.ox + dx, best.oy + dy);
        if (score < best.score - options_.spread_score_drop) continue;
        const Eigen::Vector3d d(dx * cell, dy * cell, dk * step);
        sum += d;
        sum2 += d * d.transpose();
        ++count;
      }
    }
  }
  out.spread_candidates = s.scored - before;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  if (count > 0) {
    const Eigen::Vector3d mean = sum / count;
    cov = sum2 / count - mean * mean.transpose();
  }
  cov.diagonal() += Eigen::Vector3d(cell * cell / 12, cell * cell / 12, step * step / 12);
  out.spread = cov;
  return out;
}

PlanMatch PlanMatcher::Match(const PlanScan& scan, const Pose2& prior, const SearchWindow& window,
                             double min_score, int num_modes) const {
  return Run(scan, prior, window, min_score, num_modes, /*global=*/false, /*exhaustive=*/false);
}

PlanMatch PlanMatcher::MatchGlobal(const PlanScan& scan, double min_score, int num_modes) const {
  return Run(scan, {}, {}, min_score, num_modes, /*global=*/true, /*exhaustive=*/false);
}

PlanMatch PlanMatcher::MatchExhaustive(const PlanScan& scan, const Pose2& prior,
                                       const SearchWindow& window, double min_score,
                                       int num_modes) const {
  return Run(scan, prior, window, min_score, num_modes, /*global=*/false, /*exhaustive=*/true);
}

double PlanMatcher::Score(const PlanScan& scan, const Pose2& pose) const {
  ValidateScan(scan);
  Search s(*this, scan);
  s.prior = pose;
  std::vector<int> bx, by;
  s.Bin(pose.theta_rad, &bx, &by);
  return s.ScoreCells(bx, by, 0, 0, 0);
}

// ---------------------------------------------------------------------------------------------

PlanScan LocalGridScan(const std::vector<Eigen::Vector2d>& points_m, double cell_m,
                       bool weight_by_count) {
  Check(std::isfinite(cell_m) && cell_m > 0 && cell_m <= 1, "local_grid", "cell_m", cell_m,
        "must be in (0, 1]");
  struct Binned {
    long long iy, ix;
    Eigen::Vector2d p;
  };
  std::vector<Binned> b;
  b.reserve(points_m.size());
  for (const Eigen::Vector2d& p : points_m) {
    if (!p.allFinite()) continue;
    b.push_back({static_cast<long long>(std::floor(p.y() / cell_m)),
                 static_cast<long long>(std::floor(p.x() / cell_m)), p});
  }
  std::stable_sort(b.begin(), b.end(), [](const Binned& l, const Binned& r) {
    return l.iy != r.iy ? l.iy < r.iy : l.ix < r.ix;
  });
  PlanScan scan;
  for (size_t i = 0; i < b.size();) {
    size_t j = i;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    while (j < b.size() && b[j].iy == b[i].iy && b[j].ix == b[i].ix) sum += b[j++].p;
    scan.points_m.push_back(sum / static_cast<double>(j - i));
    if (weight_by_count) scan.weights.push_back(static_cast<double>(j - i));
    i = j;
  }
  return scan;
}

PlanScan RayCastScan(const cv::Mat& wall_mask, double m_per_px, const Pose2& pose, double fov_rad,
                     int beams, double max_range_m) {
  if (wall_mask.empty() || wall_mask.type() != CV_8UC1) {
    throw wf::InputError("ray_cast: the wall mask must be a non-empty CV_8UC1 image");
  }
  Check(std::isfinite(m_per_px) && m_per_px > 0, "ray_cast", "m_per_px", m_per_px, "must be > 0");
  Check(fov_rad > 0 && fov_rad <= 2 * kPi, "ray_cast", "fov_rad", fov_rad, "must be in (0, 2 pi]");
  Check(beams >= 1 && beams <= 1000000, "ray_cast", "beams", beams, "must be in [1, 1000000]");
  Check(std::isfinite(max_range_m) && max_range_m > 0, "ray_cast", "max_range_m", max_range_m,
        "must be > 0");
  const bool all_round = fov_rad >= 2 * kPi - 1e-9;
  const double spacing = all_round ? 2 * kPi / beams : (beams > 1 ? fov_rad / (beams - 1) : 0.0);
  const double first = all_round ? 0.0 : (beams > 1 ? -fov_rad / 2 : 0.0);
  const int W = wall_mask.cols, H = wall_mask.rows;
  const double u0 = pose.x_m / m_per_px, v0 = (H - 1) - pose.y_m / m_per_px;
  const double max_t = max_range_m / m_per_px;
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  PlanScan scan;
  for (int b = 0; b < beams; ++b) {
    const double a = pose.theta_rad + first + b * spacing;
    const double du = std::cos(a), dv = -std::sin(a);
    for (double t = 0; t <= max_t; t += 0.25) {
      const double u = u0 + t * du, v = v0 + t * dv;
      const long iu = std::lround(u), iv = std::lround(v);
      if (iu < 0 || iv < 0 || iu >= W || iv >= H) break;
      if (wall_mask.at<uint8_t>(static_cast<int>(iv), static_cast<int>(iu)) == 0) continue;
      const double x = u * m_per_px - pose.x_m, y = (H - 1 - v) * m_per_px - pose.y_m;
      scan.points_m.emplace_back(c * x + s * y, -s * x + c * y);
      break;
    }
  }
  return scan;
}

}  // namespace navstack
