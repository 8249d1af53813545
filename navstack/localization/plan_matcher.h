// Matching what the walker sees against the floor plan: a branch-and-bound correlative scan matcher
// (Olson, "Real-time correlative scan matching", ICRA 2009; the layout of Cartographer's
// FastCorrelativeScanMatcher2D, Hess et al., ICRA 2016). Our own code.
//
// The map (PlanGrid) comes from the PARSED plan image: a wall mask in plan pixels and its scale,
// never the simulator's truth.
//  1. Likelihood grid: cv::distanceTransform of the wall mask (in plan pixels, converted to
//     metres), then per cell of cell_size_m the smallest distance d of its pixels to a wall, and
//     the value exp(-d^2 / (2 sigma_m^2)) in [0, 1] (stored as uint16); 0 beyond the plan.
//  2. Max-pooled grids for depths d = 0..branch_and_bound_depth: cell (x, y) of depth d holds the
//     largest likelihood over the 2^d x 2^d cells [x, x + 2^d) x [y, y + 2^d) (Cartographer's
//     precomputation grids: a sliding-window maximum of width 2^d, here built by doubling, since
//     the window of 2^d is the union of two windows of 2^(d-1)). Built once per plan; every match
//     reads them.
//
// A scan is 2-D points in metres in the walker's frame (x forward, y left, on the floor), for
// example the wall-height depth points of the last few frames projected at their VO poses, with
// optional weights. Its score at a pose is the weighted mean likelihood of its points there.
//
// Match(scan, prior, window):
//  1. Rotations: angular step = acos(1 - r^2 / (2 R^2)) for cell size r and the scan's largest
//     range R, at most max_range_m (the farthest point moves by at most one cell per step), or the
//     option's fixed step;
//     2 ceil(window / step) + 1 rotations about the prior heading (the whole circle for a global
//     search).
//  2. Per rotation, the scan is rotated and placed at the prior position and its points binned to
//     cells once; a candidate is then (rotation, integer x and y cell offsets), so scoring it is a
//     sum of table reads.
//  3. Candidates at the coarsest depth D tile the window with a stride of 2^D cells and are scored
//     on the depth-D grid: an upper bound of the score of every finer candidate they cover.
//  4. Depth-first branch and bound: candidates sorted by score, best first; each splits into four
//     children at depth - 1, scored, sorted and searched in turn; a candidate whose bound is below
//     the bound so far (the best leaf's score, or with num_modes > 1 the last kept mode's) ends its
//     list. Leaves (depth 0) are exact scores, the same as MatchExhaustive computes, so the best
//     pose is exactly the exhaustive search's. Equal scores are common (a view along a featureless
//     corridor; thin plan lines saturate whole cells): they go to the pose nearest the prior, then
//     the smallest turn from it, in both searches, and a candidate whose bound only equals the
//     bound so far is still searched unless none of its leaves can lie nearer.
//  5. Modes: up to num_modes (an argument) best leaves that lie at least mode_separation_m or
//     mode_separation_rad apart, best first, so a symmetric corridor shows as two modes of (nearly)
//     equal score. Modes after the first are the best distinct leaves the search met, pruned with
//     their own score as the bound; they are exact unless a better leaf merged two kept modes (then
//     one is lost).
//  6. Spread: every pose within spread_cells cells and spread_steps angular steps of the best is
//     scored; those within spread_score_drop of the best score give a sample covariance, plus the
//     grid's discretisation (cell^2 / 12, step^2 / 12). A measure of how flat the peak is (along a
//     featureless corridor it grows to the neighbourhood's size), not a calibrated covariance.
//
// Frames: plan metres, x = u * m_per_px, y = (rows - 1 - v) * m_per_px for mask pixel (u, v) (as
// worlds/plan_truth.h writes for generated plans), z up; theta from +x, counter-clockwise.
// Deterministic. A PlanMatcher is immutable after construction: Match may run concurrently.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace navstack {

struct Pose2 {
  double x_m = 0;
  double y_m = 0;
  double theta_rad = 0;
};

struct PlanGridOptions {
  double cell_size_m = 0.05;  // (0.005, 1]
  double sigma_m = 0.1;       // likelihood falloff with the distance to a wall, (0, 5]
  // Throws wf::InputError naming the field, e.g. "plan_grid.sigma_m = 0: must be in (0, 5]".
  void Validate() const;
};

// The likelihood of a wall per cell. Cell (ix, iy) covers plan x in [x0 + ix c, x0 + (ix + 1) c)
// and y in [y0 + iy c, ...) with c = cell_size_m and (x0, y0) = (-m_per_px / 2, -m_per_px / 2),
// the plan image's lower-left corner.
class PlanGrid {
 public:
  // `wall_mask`: CV_8UC1, nonzero = wall, in plan pixels; `m_per_px` > 0. Throws wf::InputError
  // naming the argument for an empty mask, another type, a mask without walls, a bad scale, a grid
  // of more than 2^24 cells (200 m x 200 m at 5 cm: the matcher keeps 8 uint16 levels of it), or
  // bad options.
  PlanGrid(const cv::Mat& wall_mask, double m_per_px, const PlanGridOptions& options = {});

  int cols() const { return cols_; }  // cells along x
  int rows() const { return rows_; }  // cells along y
  double cell_size_m() const { return options_.cell_size_m; }
  const PlanGridOptions& options() const { return options_; }
  Eigen::Vector2d origin_m() const { return origin_m_; }      // lower-left corner of cell (0, 0)
  Eigen::Vector2i CellOf(const Eigen::Vector2d& xy_m) const;  // may lie outside the grid
  Eigen::Vector2d CellCentre(int ix, int iy) const;
  // Likelihood in [0, 1]; 0 outside the grid.
  double Likelihood(int ix, int iy) const;
  // Raw value in [0, kMaxValue].
  uint16_t Value(int ix, int iy) const;
  static constexpr uint16_t kMaxValue = 65535;

 private:
  PlanGridOptions options_;
  int cols_ = 0, rows_ = 0;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  std::vector<uint16_t> cells_;  // row iy, column ix: cells_[iy * cols_ + ix]
};

// Points in metres in the walker's frame (x forward, y left). Weights: empty (all 1) or one per
// point, each >= 0 and finite, with a positive sum.
struct PlanScan {
  std::vector<Eigen::Vector2d> points_m;
  std::vector<double> weights;
};

struct SearchWindow {
  double linear_m = 1.0;      // half-width in x and in y, >= 0
  double angular_rad = 0.35;  // half-width, [0, pi] (pi: every heading)
};

struct PlanMatcherOptions {
  int branch_and_bound_depth = 7;  // coarsest depth D, [0, 12] (2^D cells a side)
  double angular_step_rad = 0;     // 0: from the scan's range (see above); else (0, 0.5]
  // With the step from the range, the range counted is at most this: a stray far point (a depth
  // reading through a window) would otherwise multiply the rotations searched. (0, 100]
  double max_range_m = 10.0;
  double mode_separation_m = 1.0;    // modes lie farther apart than this, > 0
  double mode_separation_rad = 0.5;  // ... or turned by more than this, > 0
  int spread_cells = 3;              // spread neighbourhood, [0, 20]
  int spread_steps = 3;              // [0, 20]
  double spread_score_drop = 0.05;   // [0, 1]
  // Throws wf::InputError naming the field, e.g. "plan_matcher.spread_cells = -1: must be in ...".
  void Validate() const;
};

struct PlanMode {
  Pose2 pose;
  double score = 0;  // weighted mean likelihood of the scan's points, [0, 1]
};

struct PlanMatch {
  bool found = false;  // a pose scored at least min_score
  Pose2 pose;          // the best (the prior when not found)
  double score = 0;    // its score; 0 when not found
  // Best first; modes[0] is the best. Empty when not found.
  std::vector<PlanMode> modes;
  // Score of the best distinct pose after the best (modes[1]), 0 when there is none; a ratio
  // runner_up_score / score near 1 means the match is ambiguous.
  double runner_up_score = 0;
  // Spread of the poses near the best that score nearly as well: (x, y, theta) covariance, m^2 and
  // rad^2, on plan axes. Saturates at the neighbourhood's own spread (spread_cells = 3: 0.1 m sd
  // with 5 cm cells), so a value near that means "flat in this direction", not "0.1 m". Zero when
  // not found.
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  long candidates_scored = 0;  // by the search, every depth
  long candidates_total = 0;   // finest-level candidates in the window (what exhaustive scores)
  long spread_candidates = 0;  // scored for the spread
  double angular_step_rad = 0;
  int rotations = 0;
  int depth = 0;  // coarsest depth used
};

class PlanMatcher {
 public:
  // Precomputes the max-pooled grids. Throws wf::InputError for bad options.
  explicit PlanMatcher(PlanGrid grid, const PlanMatcherOptions& options = {});

  // Branch and bound over the window around `prior`, keeping up to `num_modes` distinct poses
  // (1 while tracking: the bound is then the best score, which prunes hardest; 2 or more when lost,
  // to see an ambiguity). Throws wf::InputError for an empty scan, non-finite points or prior, bad
  // weights, a bad window, min_score outside [0, 1] or num_modes outside [1, 16].
  PlanMatch Match(const PlanScan& scan, const Pose2& prior, const SearchWindow& window,
                  double min_score, int num_modes = 1) const;
  // The whole grid, every heading.
  PlanMatch MatchGlobal(const PlanScan& scan, double min_score, int num_modes = 2) const;
  // Every finest-level candidate of the same window (the reference for tests): the same pose and
  // score as Match, candidates_scored = candidates_total.
  PlanMatch MatchExhaustive(const PlanScan& scan, const Pose2& prior, const SearchWindow& window,
                            double min_score, int num_modes = 1) const;
  // The score of the scan at `pose` on the finest grid (binned as the matcher bins it).
  double Score(const PlanScan& scan, const Pose2& pose) const;

  const PlanGrid& grid() const { return grid_; }
  const PlanMatcherOptions& options() const { return options_; }
  // Depth-d grid: the largest Value over cells [ix, ix + 2^d) x [iy, iy + 2^d) (0 beyond the grid).
  uint16_t MaxPooled(int depth, int ix, int iy) const;

 private:
  struct Level {
    int pad = 0;  // 2^d - 1: cell (ix, iy) is stored at (ix + pad, iy + pad)
    int cols = 0, rows = 0;
    std::vector<uint16_t> cells;
  };
  struct Search;
  PlanMatch Run(const PlanScan& scan, const Pose2& prior, const SearchWindow& window,
                double min_score, int num_modes, bool global, bool exhaustive) const;

  PlanGrid grid_;
  PlanMatcherOptions options_;
  std::vector<Level> levels_;
};

// The local 2-D grid of what the camera saw as a scan: `points_m` (walker frame, e.g. the
// wall-height depth points of the last few frames projected on the floor at their VO poses) binned
// into cells of `cell_m` about the walker, one point per occupied cell at the mean of its points,
// ordered by cell (row by row, from the lowest y). Weights: with `weight_by_count`, the number of
// points in the cell; else none (all 1), so that a near wall seen by many pixels does not outweigh
// a far one.
// Non-finite points are dropped. Throws wf::InputError when cell_m is not in (0, 1].
PlanScan LocalGridScan(const std::vector<Eigen::Vector2d>& points_m, double cell_m,
                       bool weight_by_count = false);

// A synthetic scan for tests and benchmarks: rays from `pose` over [-fov/2, fov/2] about its
// heading (beams rays, evenly spaced; fov 2 pi: all round), each stopped at the first wall pixel of
// the mask (nonzero) within max_range_m; rays that hit nothing give no point. Marched at a quarter
// pixel. Throws wf::InputError for a bad mask, scale, fov, beam count or range.
PlanScan RayCastScan(const cv::Mat& wall_mask, double m_per_px, const Pose2& pose, double fov_rad,
                     int beams, double max_range_m);

}  // namespace navstack
