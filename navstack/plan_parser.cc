#include "navstack/plan_parser.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <regex>
#include <set>
#include <utility>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/text.h"
#include "navstack/plan_skeleton.h"
#include "navstack/quad_corners.h"

namespace navstack {
namespace {

using Clock = std::chrono::steady_clock;

struct Box {
  cv::Rect r;
  bool used = false;
};

struct Group {
  cv::Rect r;          // union of the characters, working-image pixels
  int count = 0;
  double char_px = 0;  // median character height (in reading direction)
  bool vertical = false;
};

// cv::connectedComponentsWithStats, with the stats this file uses (box and area, CC_STAT_* columns;
// no centroids) taken in one pass over the labels: OpenCV's own pass costs 3 to 6 times the labelling
// on a 4-megapixel plan. Same labels (same algorithm); returns the number of labels, background included.
int LabelComponents(const cv::Mat& binary, int connectivity, cv::Mat& labels, cv::Mat& stats) {
  const int n = cv::connectedComponents(binary, labels, connectivity, CV_32S);
  std::vector<int> x0(n, labels.cols), y0(n, labels.rows), x1(n, -1), y1(n, -1), area(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols;) {
      // Runs of one label: a plan's free space and strokes come in long runs.
      const int l = row[x];
      const int start = x;
      while (x < labels.cols && row[x] == l) ++x;
      area[l] += x - start;
      x0[l] = std::min(x0[l], start), x1[l] = std::max(x1[l], x - 1);
      y0[l] = std::min(y0[l], y), y1[l] = y;
    }
  }
  stats.create(n, 5, CV_32S);
  for (int l = 0; l < n; ++l) {
    int* st = stats.ptr<int>(l);
    st[cv::CC_STAT_LEFT] = x0[l], st[cv::CC_STAT_TOP] = y0[l];
    st[cv::CC_STAT_WIDTH] = x1[l] - x0[l] + 1, st[cv::CC_STAT_HEIGHT] = y1[l] - y0[l] + 1;
    st[cv::CC_STAT_AREA] = area[l];
  }
  return n;
}

cv::Mat ToGray(const cv::Mat& image) {
  cv::Mat gray;
  if (image.type() == CV_8UC1) {
    gray = image.clone();
  } else if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC4) {
    // Composite on white: transparent pixels of a PNG are background.
    gray.create(image.size(), CV_8UC1);
    for (int y = 0; y < image.rows; ++y) {
      const cv::Vec4b* in = image.ptr<cv::Vec4b>(y);
      uchar* o = gray.ptr<uchar>(y);
      for (int x = 0; x < image.cols; ++x) {
        const int a = in[x][3];
        const int g = (29 * in[x][0] + 150 * in[x][1] + 77 * in[x][2]) >> 8;
        o[x] = static_cast<uchar>((g * a + 255 * (255 - a)) / 255);
      }
    }
  } else {
    throw wf::InputError("plan image: unsupported pixel type (expected 8-bit grey, BGR or BGRA)");
  }
  return gray;
}

/* Dominant wall direction: strong gradients vote with their magnitude for their orientation modulo
 * 90 degrees (walls dominate a plan's edges); the peak of the histogram, refined by a parabola. */
double EstimateSkewDeg(const cv::Mat& small, double max_deg) {
  cv::Mat gx, gy;
  cv::Sobel(small, gx, CV_32F, 1, 0);
  cv::Sobel(small, gy, CV_32F, 0, 1);
  constexpr double kBin = 0.1;
  const int half = static_cast<int>(std::ceil(max_deg / kBin));
  std::vector<double> hist(2 * half + 1, 0.0);
  for (int y = 0; y < small.rows; ++y) {
    const float* px = gx.ptr<float>(y);
    const float* py = gy.ptr<float>(y);
    for (int x = 0; x < small.cols; ++x) {
      const double m = std::abs(px[x]) + std::abs(py[x]);
      if (m < 200) continue;
      double a = std::atan2(py[x], px[x]) * 180.0 / CV_PI;
      a = std::fmod(a + 405.0, 90.0) - 45.0;  // (-45, 45]
      const int bin = static_cast<int>(std::lround(a / kBin)) + half;
      if (bin >= 0 && bin < static_cast<int>(hist.size())) hist[bin] += m;
    }
  }
  // Smooth over +-0.3 degrees, then take the peak.
  std::vector<double> sm(hist.size(), 0.0);
  for (int i = 0; i < static_cast<int>(hist.size()); ++i) {
    for (int k = -3; k <= 3; ++k) {
      if (i + k >= 0 && i + k < static_cast<int>(hist.size())) sm[i] += hist[i + k];
    }
  }
  const int peak = static_cast<int>(std::max_element(sm.begin(), sm.end()) - sm.begin());
  if (sm[peak] <= 0) return 0.0;
  double offset = 0.0;
  if (peak > 0 && peak + 1 < static_cast<int>(sm.size())) {
    const double d = sm[peak - 1] - 2 * sm[peak] + sm[peak + 1];
    if (d < 0) offset = 0.5 * (sm[peak - 1] - sm[peak + 1]) / d;
  }
  return (peak - half + offset) * kBin;
}

/* A bright sheet (the posted plan) photographed on a darker background: the largest bright region,
 * when it covers a fair part of the picture without being all of it, simplified to 4 corners
 * (top-left, top-right, bottom-right, bottom-left; input pixels). */
std::optional<std::array<cv::Point2f, 4>> FindSheet(const cv::Mat& gray) {
  const double f = std::min(1.0, 600.0 / std::max(gray.cols, gray.rows));
  cv::Mat small, bw;
  cv::resize(gray, small, {}, f, f, cv::INTER_AREA);
  cv::threshold(small, bw, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bw, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  int best = -1;
  double best_area = 0;
  for (int i = 0; i < static_cast<int>(contours.size()); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) best_area = a, best = i;
  }
  const double all = static_cast<double>(small.cols) * small.rows;
  if (best < 0 || best_area < 0.2 * all || best_area > 0.9 * all) return std::nullopt;
  std::vector<cv::Point> hull, poly;
  cv::convexHull(contours[best], hull);
  cv::approxPolyDP(hull, poly, 0.02 * cv::arcLength(hull, true), true);
  if (poly.size() != 4) return std::nullopt;
  std::array<cv::Point2f, 4> q = OrderQuadCorners(poly);
  for (cv::Point2f& c : q) c = cv::Point2f((c.x + 0.5f) / f - 0.5f, (c.y + 0.5f) / f - 0.5f);
  return q;
}

using wf::Upper;

/* Hairline glyphs break apart under Canny where a stroke thins (the waist of an 8, the joint of a
 * 2's diagonal, a 1's flag): pieces stacked on each other whose boxes touch or overlap, with the
 * union still shaped like one character (pieces of similar width unless one is a speck below
 * character size, no wider than the wider piece, at most about twice as tall as the taller one), become
 * one box. Side-by-side pieces are left alone: those are neighbouring
 * characters. */
void MergeGlyphFragments(std::vector<cv::Rect>& rs, int min_char_px, int max_char_px) {
  std::sort(rs.begin(), rs.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.x < b.x; });
  std::vector<char> gone(rs.size(), 0);
  for (int pass = 0; pass < 3; ++pass) {
    bool merged = false;
    for (size_t i = 0; i < rs.size(); ++i) {
      if (gone[i]) continue;
      for (size_t j = i + 1; j < rs.size(); ++j) {
        if (rs[j].x >= rs[i].x + rs[i].width) break;
        if (gone[j]) continue;
        cv::Rect& a = rs[i];
        const cv::Rect& b = rs[j];
        const int x_overlap = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
        if (x_overlap < 0.5 * std::min(a.width, b.width)) continue;
        const int y_gap = std::max(a.y, b.y) - std::min(a.y + a.height, b.y + b.height);
        if (y_gap > 1) continue;
        const cv::Rect u = a | b;
        const cv::Rect& small = a.area() < b.area() ? a : b;
        const bool speck = std::max(small.width, small.height) < min_char_px;
        if (u.height > max_char_px || u.width > 1.25 * std::max(a.width, b.width) ||
            (std::min(a.width, b.width) < 0.3 * std::max(a.width, b.width) && !speck) ||
            u.height > 2.05 * std::max(a.height, b.height) || u.height < 1.2 * u.width) {
          continue;
        }
        // A box mostly inside the other is an inner ring or a character inside a room outline (double-
        // line walls draw each room as its own small contour), not a fragment.
        if ((a & b).area() > 0.6 * std::min(a.area(), b.area())) continue;
        a = u;
        gone[j] = 1;
        merged = true;
      }
    }
    if (!merged) break;
  }
  size_t k = 0;
  for (size_t i = 0; i < rs.size(); ++i) {
    if (!gone[i]) rs[k++] = rs[i];
  }
  rs.resize(k);
}

// Links each box to its nearest follower along the reading direction (x, or y when `vertical`),
// then keeps chains of 3 or more: the triplet rule, for runs of any length.
// Characters one box holds, from its length in character heights.
int CharsInBox(double len, double size) {
  const double ratio = len / size;
  return ratio <= 1.15 ? 1 : ratio <= 1.9 ? 2 : static_cast<int>(std::lround(ratio / 0.7));
}

/* Does a box of several touching characters (a blurred photo joins a whole number into one edge
 * component) look like text rather than a room outline or a wall stub? The line through its middle,
 * along the reading direction, crosses edges at least twice per character. */
bool CrossesLikeText(const cv::Mat& edges, const cv::Rect& r, bool vertical, int chars) {
  int crossings = 0;
  bool in = false;
  const int n = vertical ? r.height : r.width;
  for (int k = 0; k < n; ++k) {
    const bool e = vertical ? edges.at<uchar>(r.y + k, r.x + r.width / 2) != 0
                            : edges.at<uchar>(r.y + r.height / 2, r.x + k) != 0;
    if (e && !in) ++crossings;
    in = e;
  }
  return crossings >= 2 * chars;
}

std::vector<Group> GroupCharacters(std::vector<Box>& boxes, const cv::Mat& edges, bool vertical, int min_count) {
  auto along = [&](const cv::Rect& r) { return vertical ? r.y : r.x; };
  auto len = [&](const cv::Rect& r) { return vertical ? r.height : r.width; };
  auto across = [&](const cv::Rect& r) { return vertical ? r.x : r.y; };
  auto size = [&](const cv::Rect& r) { return vertical ? r.width : r.height; };  // character height
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
    // Up to 1.9 heights long: two characters that touch (resampling, tight kerning) make one box;
    // up to 3.6 (five characters) when the box crosses edges like text.
    if (boxes[i].used) continue;
    const cv::Rect& r = boxes[i].r;
    if (len(r) <= 1.9 * size(r) ||
        (len(r) <= 3.6 * size(r) && CrossesLikeText(edges, r, vertical, CharsInBox(len(r), size(r))))) {
      order.push_back(i);
    }
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return along(boxes[a].r) < along(boxes[b].r); });
  std::vector<int> parent(boxes.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); };
  for (size_t oi = 0; oi < order.size(); ++oi) {
    const cv::Rect& a = boxes[order[oi]].r;
    const int a_end = along(a) + len(a);
    int best = -1;
    double best_gap = 1e9;
    for (size_t oj = oi + 1; oj < order.size(); ++oj) {
      const cv::Rect& b = boxes[order[oj]].r;
      if (along(b) > a_end + 1.4 * size(a)) break;
      const double h = std::max(size(a), size(b));
      if (along(b) > a_end + 0.7 * h) continue;
      const double gap = along(b) - a_end;
      if (gap < -0.3 * std::min(len(a), len(b))) continue;
      const double ratio = static_cast<double>(std::max(size(a), size(b))) / std::min(size(a), size(b));
      if (ratio > 1.9) continue;
      const int overlap = std::min(across(a) + size(a), across(b) + size(b)) - std::max(across(a), across(b));
      if (overlap < 0.5 * std::min(size(a), size(b))) continue;
      if (gap < best_gap) best_gap = gap, best = order[oj];
    }
    if (best >= 0) parent[find(order[oi])] = find(best);
  }
  std::map<int, std::vector<int>> chains;
  for (int i : order) chains[find(i)].push_back(i);
  std::vector<Group> groups;
  for (auto& [root, members] : chains) {
    int chars = 0;
    for (int m : members) chars += CharsInBox(len(boxes[m].r), size(boxes[m].r));
    if (chars < min_count || chars > 14) continue;
    Group g;
    g.vertical = vertical;
    g.count = chars;
    g.r = boxes[members[0]].r;
    std::vector<int> sizes;
    for (int m : members) g.r |= boxes[m].r, sizes.push_back(size(boxes[m].r)), boxes[m].used = true;
    std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
    g.char_px = sizes[sizes.size() / 2];
    groups.push_back(g);
  }
  return groups;
}

constexpr double kInkSplit = 0.45;

cv::Mat PrepareCrop(const cv::Mat& gray, const Group& g, int rotate_code, bool thicken, bool* thickened = nullptr) {
  const int pad = static_cast<int>(std::ceil(0.3 * g.char_px)) + 2;
  const cv::Rect roi = (g.r + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & cv::Rect(0, 0, gray.cols, gray.rows);
  cv::Mat crop = gray(roi).clone();
  const double s = std::clamp(40.0 / g.char_px, 0.5, 4.0);
  if (std::abs(s - 1.0) > 0.05) cv::resize(crop, crop, {}, s, s, s > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
  {
    // Otsu's split, but no lighter than 45 % of the way from the ink to the paper: the grey rims of
    // blurred strokes then stay paper, and the small loops of 6, 8, 9 stay open.
    int hist[256] = {0};
    for (int y = 0; y < crop.rows; ++y) {
      const uchar* p = crop.ptr<uchar>(y);
      for (int x = 0; x < crop.cols; ++x) ++hist[p[x]];
    }
    const int n = crop.rows * crop.cols;
    int ink = 0, paper = 255;
    for (int acc = 0; ink < 255 && (acc += hist[ink]) < 0.02 * n;) ++ink;
    for (int acc = 0; paper > 0 && (acc += hist[paper]) < 0.3 * n;) --paper;
    cv::Mat tmp;
    const double otsu = cv::threshold(crop, tmp, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    const double t = std::min(otsu, ink + kInkSplit * (paper - ink));
    cv::threshold(crop, crop, t, 255, cv::THRESH_BINARY);
  }
  {
    // Ink that does not reach into the characters' own box is a neighbour caught by the padding (a
    // wall line just above the number, an arc beside it): tesseract often reads nothing at all then.
    // So is a wall corner that the padding cuts.
    const cv::Rect core(cvRound((g.r.x - roi.x) * s), cvRound((g.r.y - roi.y) * s), cvRound(g.r.width * s),
                        cvRound(g.r.height * s));
    cv::Mat lab, st;
    const int n = LabelComponents(255 - crop, 8, lab, st);
    for (int k = 1; k < n; ++k) {
      const cv::Rect b(st.at<int>(k, 0), st.at<int>(k, 1), st.at<int>(k, 2), st.at<int>(k, 3));
      // Ink reaching the crop's edge from outside the characters' box is a wall or an arc passing by.
      const bool edge = b.x == 0 || b.y == 0 || b.x + b.width == crop.cols || b.y + b.height == crop.rows;
      if ((b & core).area() == 0 || (edge && (b & core).area() < 0.5 * b.area())) crop.setTo(255, lab == k);
    }
  }
  // Plans print numbers in hairline fonts; tesseract reads strokes of a few pixels far better. The
  // strokes are thickened up to about a tenth of the character height, by what they lack: a blurred
  // photo's strokes come out of the threshold bold already, and more would close the loops of 6, 8, 9.
  if (thickened) *thickened = false;
  if (thicken) {
    const cv::Mat ink = crop == 0;
    cv::Mat inner;
    cv::erode(ink, inner, cv::Mat());  // 3x3: boundary = ink - inner
    const double area = cv::countNonZero(ink), boundary = area - cv::countNonZero(inner);
    const double width_px = boundary > 0 ? 2.0 * area / boundary : 0.0;
    const int k = static_cast<int>(std::round(s * g.char_px / 10.0 - width_px)) + 1;
    if (area > 0 && k >= 2) {
      cv::erode(crop, crop, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
      if (thickened) *thickened = true;
    }
  }
  cv::copyMakeBorder(crop, crop, 16, 16, 16, 16, cv::BORDER_CONSTANT, cv::Scalar(255));
  if (rotate_code >= 0) cv::rotate(crop, crop, rotate_code);
  return crop;
}

Eigen::Vector2d ToE(const cv::Point2d& p) { return {p.x, p.y}; }

/* The quarter arc a door leaf sweeps, fitted to the sector's boundary: the sector's pixels next to
 * ink, less those on straight axis-aligned runs (the leaf drawn open, the wall's face and ends), make
 * a circle fitted by least squares (Kasa: x^2 + y^2 + D x + E y + F = 0), refitted without the points
 * more than 1.5 px off it. Those pixels lie half a pixel inside the arc's ink, whose centre line is
 * half a stroke further out: the stroke is measured outward from each point. Straight parts cut out
 * of the sector (a room's core, a door frame) do not matter, nor where the hinge is; a double door's
 * two arcs, a sliding door's lines or a sector that is no swing fit badly and give nothing. */
struct SwingArc {
  double radius_px = 0;  // to the middle of the arc's stroke
  double rms_px = 0;     // of the fit
  int points = 0;
  Eigen::Vector2d centre_px{0, 0};  // the hinge, in the sector's pixels
};

std::optional<SwingArc> FitSwingArc(const cv::Mat& sector, const cv::Mat& ink) {
  const int w = sector.cols, h = sector.rows;
  auto in = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && sector.at<uchar>(y, x) != 0; };
  auto inky = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && ink.at<uchar>(y, x) != 0; };
  // Boundary pixels, with which sides face ink: 1 left, 2 right, 4 up, 8 down.
  cv::Mat side(h, w, CV_8UC1, cv::Scalar(0));
  const cv::Rect box = cv::boundingRect(sector);
  if (box.width < 6 || box.height < 6) return std::nullopt;
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!in(x, y)) continue;
      side.at<uchar>(y, x) = (inky(x - 1, y) ? 1 : 0) | (inky(x + 1, y) ? 2 : 0) | (inky(x, y - 1) ? 4 : 0) |
                             (inky(x, y + 1) ? 8 : 0);
    }
  }
  // Straight runs: as many consecutive pixels facing ink on the same side as a quarter of the
  // sector's smaller extent (an arc of radius r runs about sqrt(2 r) pixels flat where it is tangent).
  const int run_min = std::max(6, static_cast<int>(0.45 * std::min(box.width, box.height)));
  cv::Mat straight(h, w, CV_8UC1, cv::Scalar(0));
  for (const uchar bit : {uchar(4), uchar(8)}) {  // rows: ink above or below
    for (int y = box.y; y < box.y + box.height; ++y) {
      for (int x = box.x; x < box.x + box.width;) {
        if (!(side.at<uchar>(y, x) & bit)) { ++x; continue; }
        const int x0 = x;
        while (x < box.x + box.width && (side.at<uchar>(y, x) & bit)) ++x;
        if (x - x0 >= run_min) straight(cv::Rect(x0, y, x - x0, 1)).setTo(255);
      }
    }
  }
  for (const uchar bit : {uchar(1), uchar(2)}) {  // columns: ink left or right
    for (int x = box.x; x < box.x + box.width; ++x) {
      for (int y = box.y; y < box.y + box.height;) {
        if (!(side.at<uchar>(y, x) & bit)) { ++y; continue; }
        const int y0 = y;
        while (y < box.y + box.height && (side.at<uchar>(y, x) & bit)) ++y;
        if (y - y0 >= run_min) straight(cv::Rect(x, y0, 1, y - y0)).setTo(255);
      }
    }
  }
  std::vector<Eigen::Vector2d> pts;
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (side.at<uchar>(y, x) && !straight.at<uchar>(y, x)) pts.emplace_back(x, y);
    }
  }
  if (pts.size() < 8) return std::nullopt;
  // Consensus first (the wall's ends, a frame's corner are not on the arc): every circle through
  // three of up to 20 evenly spread points, the one most points lie on within a pixel (exhaustive, so
  // deterministic); then least squares on those points, twice.
  const double size = std::max(box.width, box.height);
  std::vector<Eigen::Vector2d> hyp;
  const size_t step = (pts.size() + 19) / 20;
  for (size_t i = 0; i < pts.size(); i += step) hyp.push_back(pts[i]);
  auto inliers = [&](const Eigen::Vector2d& c, double r, std::vector<char>* keep) {
    int n = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      const bool on = std::abs((pts[i] - c).norm() - r) <= 1.0;
      n += on;
      if (keep) (*keep)[i] = on;
    }
    return n;
  };
  Eigen::Vector2d c(0, 0);
  double r = 0;
  int best = 0;
  for (size_t i = 0; i < hyp.size(); ++i) {
    for (size_t j = i + 1; j < hyp.size(); ++j) {
      for (size_t k = j + 1; k < hyp.size(); ++k) {
        const Eigen::Vector2d a = hyp[j] - hyp[i], b = hyp[k] - hyp[i];
        const double d = 2 * (a.x() * b.y() - a.y() * b.x());
        if (std::abs(d) < 1e-6) continue;
        const Eigen::Vector2d o(( b.y() * a.squaredNorm() - a.y() * b.squaredNorm()) / d,
                                (-b.x() * a.squaredNorm() + a.x() * b.squaredNorm()) / d);
        const double rr = o.norm();
        if (rr < 0.4 * size || rr > 1.6 * size) continue;
        const int n = inliers(hyp[i] + o, rr, nullptr);
        if (n > best) best = n, c = hyp[i] + o, r = rr;
      }
    }
  }
  if (best < 8) return std::nullopt;
  std::vector<char> keep(pts.size(), 0);
  double rms = 0;
  for (int pass = 0; pass < 3; ++pass) {
    // Only the arc's middle: within 15 degrees of the axes through the hinge run the leaf and the
    // wall's face, whose pixels would pull the centre off.
    inliers(c, r, &keep);
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d row(pts[i].x(), pts[i].y(), 1.0);
      A += row * row.transpose();
      b -= row * pts[i].squaredNorm();
      ++n;
    }
    if (n < 8) return std::nullopt;
    const Eigen::Vector3d s = A.ldlt().solve(b);
    c = Eigen::Vector2d(-0.5 * s.x(), -0.5 * s.y());
    const double r2 = c.squaredNorm() - s.z();
    if (!(r2 > 0)) return std::nullopt;
    r = std::sqrt(r2);
  }
  // Geometric refinement (Gauss-Newton on the distances to the circle): the algebraic fit shrinks
  // the circle on a partial arc.
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jte = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector2d d = pts[i] - c;
      const double dist = std::max(d.norm(), 1e-9);
      const Eigen::Vector3d J(-d.x() / dist, -d.y() / dist, -1.0);
      const double e = dist - r;
      JtJ += J * J.transpose();
      Jte += J * e;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jte);
    if (!step.allFinite()) return std::nullopt;
    c += step.head<2>(), r += step.z();
    if (step.norm() < 1e-4) break;
  }
  {
    double sum = 0;
    int m = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!keep[i]) continue;
      const double e = (pts[i] - c).norm() - r;
      sum += e * e, ++m;
    }
    rms = std::sqrt(sum / std::max(m, 1));
  }
  // The fitted arc must be the sector's outline: the sector within the circle (a quarter disc or
  // two, with the gap's part through the wall), its far side on it.
  int kept = 0;
  std::vector<int> stroke;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!keep[i]) continue;
    ++kept;
    const Eigen::Vector2d u = (pts[i] - c).normalized();
    int k = 1;
    while (k <= 8) {
      const Eigen::Vector2d q = pts[i] + u * k;
      if (!inky(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())))) break;
      ++k;
    }
    if (k > 1 && k <= 8) stroke.push_back(k - 1);
  }
  if (stroke.size() < 4 || r > 1.6 * std::max(box.width, box.height) || r < 0.5 * std::max(box.width, box.height)) {
    return std::nullopt;
  }
  std::nth_element(stroke.begin(), stroke.begin() + stroke.size() / 2, stroke.end());
  const double stroke_px = stroke[stroke.size() / 2];
  return SwingArc{r + 0.5 + 0.5 * stroke_px, rms, kept, c};
}

}  // namespace

std::string LandmarkKind(const std::string& word) {
  static const char* const kWords[] = {"EXIT",     "MEN",      "WOMEN",   "ELEVATOR", "ELEVATORS",
                                       "LIFT",     "STAIRS",   "STAIR",   "HALLWAY",  "HALL",
                                       "CORRIDOR", "LOUNGE",   "ENTRANCE", "WALKWAY", "COURT",
                                       "MAJLIS",   "LOBBY",    "RESTROOM", "TOILET",  "KITCHEN",
                                       "PANTRY",   "RECEPTION"};
  const std::string u = Upper(word);
  std::string best;
  int best_d = 99;
  for (const char* w : kWords) {
    const int d = EditDistance(u, w);
    const int allowed = std::string(w).size() >= 5 ? 1 : 0;
    if (d <= allowed && d < best_d) best_d = d, best = w;
  }
  // A word of 4 or more letters read without its last or its first letter: that letter touched a
  // line (an EXIT box drawn into the exit door's arc joins the T to the arc, or its frame to the E)
  // and was no character.
  for (const char* w : kWords) {
    const std::string word(w);
    if (best.empty() && word.size() >= 4 && (u == word.substr(0, word.size() - 1) || u == word.substr(1))) best = word;
  }
  // The first half or more of a long word (7 letters or more), 4 letters at least: the rest ran into
  // a wall line or a door's arc drawn across it ("entr|ance" on the CS plan's lobby).
  for (const char* w : kWords) {
    const std::string word(w);
    if (best.empty() && word.size() >= 7 && u.size() >= 4 && 2 * u.size() >= word.size() &&
        word.compare(0, u.size(), u) == 0) {
      best = word;
    }
  }
  return best;
}

std::string RoomLabel(const std::string& text) {
  static const std::regex kRoom("^[A-Z]?[0-9]{3,5}[A-Z]?$");
  std::string u = Upper(text);
  if (std::regex_match(u, kRoom)) return u;
  // Digit look-alikes inside a mostly numeric string.
  int digits = 0;
  for (char c : u) digits += std::isdigit(static_cast<unsigned char>(c)) != 0;
  if (u.size() < 3 || u.size() > 6 || digits + 1 < static_cast<int>(u.size())) return {};
  for (char& c : u) {
    switch (c) {
      case 'O': case 'D': case 'Q': c = '0'; break;
      case 'I': case 'L': case 'T': c = '1'; break;
      case 'Z': c = '2'; break;
      case 'S': c = '5'; break;
      case 'B': c = '8'; break;
      case 'G': c = '6'; break;
      default: break;
    }
  }
  return std::regex_match(u, kRoom) ? u : std::string();
}

void PlanParseOptions::Validate() const {
  if (!(scale_m_per_px >= 0.0)) {
    throw wf::InputError("plan.scale_m_per_px = " + std::to_string(scale_m_per_px) + ": must be > 0 (or 0 = unknown)");
  }
  if (!(door_leaf_m >= 0.5 && door_leaf_m <= 1.5)) {
    throw wf::InputError("plan.door_leaf_m = " + std::to_string(door_leaf_m) + ": must be in [0.5, 1.5]");
  }
  if (min_char_px < 4 || min_char_px > max_char_px) {
    throw wf::InputError("plan.min_char_px = " + std::to_string(min_char_px) + ": must be in [4, max_char_px]");
  }
  if (max_char_px > 1000) throw wf::InputError("plan.max_char_px = " + std::to_string(max_char_px) + ": must be <= 1000");
  if (!(max_deskew_deg >= 0.0 && max_deskew_deg <= 30.0)) {
    throw wf::InputError("plan.max_deskew_deg = " + std::to_string(max_deskew_deg) + ": must be in [0, 30]");
  }
  if (!(min_ocr_confidence >= 0.0f && min_ocr_confidence <= 100.0f)) {
    throw wf::InputError("plan.min_ocr_confidence = " + std::to_string(min_ocr_confidence) + ": must be in [0, 100]");
  }
  if (!(sure_ocr_confidence >= min_ocr_confidence && sure_ocr_confidence <= 100.0f)) {
    throw wf::InputError("plan.sure_ocr_confidence = " + std::to_string(sure_ocr_confidence) +
                         ": must be in [min_ocr_confidence, 100]");
  }
  ocr.Validate();
}

int MinPlanSidePx(const PlanParseOptions& options) { return 4 * options.min_char_px; }

ScaleEstimate EstimateScale(const std::vector<DoorRead>& swings, double leaf_m) {
  ScaleEstimate e;
  e.leaf_prior_m = leaf_m;
  std::vector<double> leaves;
  for (const DoorRead& d : swings) {
    if (d.leaf_px > 0) leaves.push_back(d.leaf_px);
  }
  if (leaves.empty()) return e;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  // A double door's leaf, a sliding door or a fit on something else is far from the plan's usual
  // leaf: only leaves within 25 % of the median count.
  const double typical = median(leaves);
  std::vector<double> scales;
  for (double l : leaves) {
    if (std::abs(l - typical) <= 0.25 * typical) scales.push_back(leaf_m / l);
  }
  e.doors = static_cast<int>(scales.size());
  e.doors_rejected = static_cast<int>(leaves.size() - scales.size());
  e.m_per_px = median(scales);
  std::vector<double> dev;
  for (double v : scales) dev.push_back(std::abs(v - e.m_per_px));
  e.mad_m_per_px = median(dev);
  std::sort(scales.begin(), scales.end());
  auto quantile = [&](double q) {
    const double pos = q * (scales.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    const double f = pos - i;
    return i + 1 < scales.size() ? scales[i] * (1 - f) + scales[i + 1] * f : scales[i];
  };
  e.q25_m_per_px = quantile(0.25), e.q75_m_per_px = quantile(0.75);
  return e;
}

PlanParser::PlanParser(const PlanParseOptions& options) : options_(options) {
  options_.Validate();
  reader_ = std::make_unique<TextReader>(options_.ocr);
}

PlanParser::~PlanParser() = default;

PlanParse PlanParser::Parse(const cv::Mat& image) {
  if (image.empty()) throw wf::InputError("plan image is empty (0 pixels)");
  const int min_side = MinPlanSidePx(options_);
  if (image.cols < min_side || image.rows < min_side) {
    throw wf::InputError("plan image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " pixels: too small to hold a plan (at least " + std::to_string(min_side) + "x" +
                         std::to_string(min_side) + " expected)");
  }
  PlanParse out;
  const auto t0 = Clock::now();
  auto t = t0;
  auto lap = [&](PlanParseTimings::Ms& slot) {
    const auto now = Clock::now();
    slot = now - t;
    t = now;
  };

  // --- preprocess: grey, deskew, ink -------------------------------------------------------------
  const cv::Mat gray0 = ToGray(image);
  cv::Mat gray = gray0;
  // Working pixels = M * input pixels (homogeneous): the sheet's perspective undone, then its rotation.
  cv::Mat M = cv::Mat::eye(3, 3, CV_64F);
  if (options_.rectify_sheet) {
    if (const auto quad = FindSheet(gray0)) {
      const auto& q = *quad;
      const double w = std::max(cv::norm(q[1] - q[0]), cv::norm(q[2] - q[3]));
      const double h = std::max(cv::norm(q[3] - q[0]), cv::norm(q[2] - q[1]));
      const std::array<cv::Point2f, 4> dst = {cv::Point2f(0, 0), cv::Point2f(w - 1, 0), cv::Point2f(w - 1, h - 1),
                                              cv::Point2f(0, h - 1)};
      M = cv::getPerspectiveTransform(q.data(), dst.data());
      cv::warpPerspective(gray0, gray, M, cv::Size(cvRound(w), cvRound(h)), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                          cv::Scalar(255));
      out.rectified = true;
    }
  }
  if (options_.max_deskew_deg > 0) {
    cv::Mat small;
    const double f = std::min(1.0, 800.0 / std::max(gray.cols, gray.rows));
    cv::resize(gray, small, {}, f, f, cv::INTER_AREA);
    out.deskew_deg = EstimateSkewDeg(small, options_.max_deskew_deg);
    // Below half a degree the estimate is mostly text and arcs, and resampling costs more (it joins
    // neighbouring characters) than the rotation does.
    if (std::abs(out.deskew_deg) > 0.5) {
      const cv::Point2f c(gray.cols / 2.0f, gray.rows / 2.0f);
      cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
      cv::getRotationMatrix2D(c, out.deskew_deg, 1.0).copyTo(R.rowRange(0, 2));
      cv::Mat rotated;
      cv::warpAffine(gray, rotated, R.rowRange(0, 2), gray.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
      gray = rotated;
      M = R * M;
    } else {
      out.deskew_deg = 0.0;
    }
  }
  const cv::Mat Minv = M.inv();
  auto apply = [](const cv::Mat& H, double x, double y) {
    const double* a = H.ptr<double>(0);
    const double* b = H.ptr<double>(1);
    const double* c = H.ptr<double>(2);
    const double wz = c[0] * x + c[1] * y + c[2];
    return cv::Point2d((a[0] * x + a[1] * y + a[2]) / wz, (b[0] * x + b[1] * y + b[2]) / wz);
  };
  auto to_input = [&](const cv::Point2d& p) { return apply(Minv, p.x, p.y); };
  cv::Mat ink;
  // A photographed sheet is blurred: its thin lines (door arcs) lose contrast, so the ink threshold is
  // lowered there lest rooms leak into the corridor.
  cv::adaptiveThreshold(gray, ink, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, 31, out.rectified ? 12 : 25);
  lap(out.timings.preprocess);

  // --- edges: Canny, connected edge pixels, one box each ------------------------------------------
  cv::Mat edges, labels, stats;
  cv::Canny(gray, edges, 60, 160);
  // Components of edge pixels joined by the ink under them: Canny breaks a hairline stroke where its
  // contrast dips (a 2's diagonal), the ink threshold does not.
  const cv::Mat strokes = edges | ink;
  const int ncomp = LabelComponents(strokes, 8, labels, stats);
  std::vector<cv::Rect> pieces;
  std::vector<Box> boxes;
  for (int i = 1; i < ncomp; ++i) {
    const cv::Rect r(stats.at<int>(i, 0), stats.at<int>(i, 1), stats.at<int>(i, 2), stats.at<int>(i, 3));
    const int big = std::max(r.width, r.height);
    if (big >= options_.min_char_px && big <= options_.max_char_px) boxes.push_back({r});
    else if (big >= 3 && big < options_.min_char_px) pieces.push_back(r);  // maybe part of a glyph
  }
  lap(out.timings.edges);

  // --- grouping: drop boxes inside characters (inner rings of 0, 8, a...), chain rows, then columns ---
  {
    const int cell = std::max(16, options_.max_char_px);
    std::map<std::pair<int, int>, std::vector<int>> grid;
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
      grid[{boxes[i].r.x / cell, boxes[i].r.y / cell}].push_back(i);
    }
    std::vector<Box> kept;
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
      const cv::Rect& a = boxes[i].r;
      bool inside = false;
      for (int gx = a.x / cell - 1; gx <= a.x / cell && !inside; ++gx) {
        for (int gy = a.y / cell - 1; gy <= a.y / cell && !inside; ++gy) {
          auto it = grid.find({gx, gy});
          if (it == grid.end()) continue;
          for (int j : it->second) {
            // Only a character's own inner ring: a container much larger than the box is a room
            // outline (double-line walls draw each room as its own small contour) or a symbol.
            if (j != i && (a & boxes[j].r) == a && boxes[j].r.area() > a.area() &&
                boxes[j].r.area() <= 12 * a.area()) {
              inside = true;
              break;
            }
          }
        }
      }
      if (!inside) kept.push_back(boxes[i]);
    }
    // Then glyph fragments are joined (after the inner rings are gone, so that a merged box never
    // swallows a character as its "inner ring"), and what is still too small is dropped.
    for (const Box& b : kept) pieces.push_back(b.r);
    MergeGlyphFragments(pieces, options_.min_char_px, options_.max_char_px);
    boxes.clear();
    for (const cv::Rect& r : pieces) {
      if (std::max(r.width, r.height) >= options_.min_char_px) boxes.push_back({r});
    }
  }
  std::vector<Group> groups = GroupCharacters(boxes, edges, false, 3);
  for (Group& g : GroupCharacters(boxes, edges, true, 3)) groups.push_back(g);
  out.candidate_regions = static_cast<int>(groups.size());
  lap(out.timings.grouping);

  // --- OCR on the candidate regions only ---------------------------------------------------------
  struct Read {
    Group g;
    TextRead t;
  };
  std::vector<Read> reads;
  for (const Group& g : groups) {
    // Thickened strokes first; the plain crop too when the reading does not have one character per
    // box. A valid reading of the right length wins, then any valid reading, then confidence.
    OcrResult best;
    std::string best_room, best_landmark;
    int best_score = -1;
    bool best_exact = false;
    // A valid reading tesseract is sure of ends the search early: more variants (the plain crop, the
    // other rotation of vertical text) would only cost OCR time (landmark words rarely have one
    // character per box, so they never reach score 3).
    auto sure = [&] { return best_score >= 2 && best.confidence >= options_.sure_ocr_confidence; };
    const std::vector<int> codes = g.vertical ? std::vector<int>{cv::ROTATE_90_CLOCKWISE, cv::ROTATE_90_COUNTERCLOCKWISE}
                                              : std::vector<int>{-1};
    for (int code : codes) {
      for (const bool thicken : {true, false}) {
        bool thickened = false;
        const cv::Mat crop = PrepareCrop(gray, g, code, thicken, &thickened);
        const OcrResult r = reader_->ReadLine(crop);
        const std::string room = RoomLabel(r.text), lm = room.empty() ? LandmarkKind(r.text) : "";
        const bool right_length = static_cast<int>(r.text.size()) == g.count;
        // Tesseract's LSTM often reports confidence 0 for a whitelisted line it read right; a room
        // label read verbatim, one character per box, is trusted whatever the confidence.
        // A landmark word is exact read whole, or without its first or last letter (LandmarkKind).
        const std::string up = Upper(r.text);
        const bool exact = right_length && ((!room.empty() && room == up) ||
                                            (!lm.empty() && (lm == up || (lm.size() >= 4 && up.size() + 1 == lm.size() &&
                                                                          (lm.compare(0, up.size(), up) == 0 ||
                                                                           lm.compare(1, up.size(), up) == 0)))));
        const bool valid = (!room.empty() || !lm.empty()) && (exact || r.confidence >= options_.min_ocr_confidence);
        const int score = (valid ? 2 : 0) + (right_length ? 1 : 0);
        if (score > best_score || (score == best_score && r.confidence > best.confidence)) {
          best = r, best_room = room, best_landmark = lm, best_score = score, best_exact = exact;
        }
        if (best_score == 3 || sure() || (thicken && !thickened)) break;  // the plain crop would be the same
      }
      if (best_score == 3 || sure()) break;
    }
    Read rd{g, {}};
    rd.t.confidence = best.confidence;
    rd.t.vertical = g.vertical;
    rd.t.text = best_room.empty() ? best.text : best_room;
    rd.t.landmark = best_landmark;
    if (best_exact || best.confidence >= options_.min_ocr_confidence) {
      if (!best_room.empty()) rd.t.kind = TextRead::Kind::kRoom;
      else if (!best_landmark.empty()) rd.t.kind = TextRead::Kind::kLandmark;
    }
    const cv::Rect& r = g.r;
    for (const cv::Point2d c : {cv::Point2d(r.x, r.y), cv::Point2d(r.x + r.width, r.y),
                                cv::Point2d(r.x + r.width, r.y + r.height), cv::Point2d(r.x, r.y + r.height)}) {
      rd.t.box_px.push_back(to_input(c));
    }
    rd.t.centre_px = ToE(to_input({r.x + r.width / 2.0, r.y + r.height / 2.0}));
    reads.push_back(rd);
  }
  // A room label trusted despite low confidence must follow the plan's own numbering: the length
  // most of the confident room labels have (stray 3-digit reads among 4-digit room numbers are noise).
  {
    std::map<size_t, int> lengths;
    for (const Read& rd : reads) {
      if (rd.t.kind == TextRead::Kind::kRoom && rd.t.confidence >= options_.min_ocr_confidence) ++lengths[rd.t.text.size()];
    }
    size_t usual = 0;
    int most = 0;
    for (auto [len, n] : lengths) {
      if (n > most) most = n, usual = len;
    }
    for (Read& rd : reads) {
      // One character too many, a '1' at an end: a wall line beside the number read as a digit.
      if (rd.t.kind == TextRead::Kind::kRoom && most >= 3 && rd.t.text.size() == usual + 1) {
        const std::string& t = rd.t.text;
        const std::string cut = t.front() == '1' ? t.substr(1) : t.back() == '1' ? t.substr(0, t.size() - 1) : "";
        if (!cut.empty() && RoomLabel(cut) == cut) rd.t.text = cut;
      }
      if (rd.t.kind == TextRead::Kind::kRoom && rd.t.confidence < options_.min_ocr_confidence && most >= 3 &&
          rd.t.text.size() != usual) {
        rd.t.kind = TextRead::Kind::kOther;
      }
    }
  }
  // One room per label: the most confident reading wins.
  std::map<std::string, int> by_label;
  for (int i = 0; i < static_cast<int>(reads.size()); ++i) {
    if (reads[i].t.kind != TextRead::Kind::kRoom) continue;
    auto [it, fresh] = by_label.insert({reads[i].t.text, i});
    if (!fresh) {
      int& k = it->second;
      const int loser = reads[i].t.confidence > reads[k].t.confidence ? k : i;
      reads[loser].t.kind = TextRead::Kind::kOther;
      k = loser == k ? i : k;
    }
  }
  lap(out.timings.ocr);

  // --- doors: free space of rooms and hallways, the D-shape sector, gap, hinge, anchor ----------
  // Free space keeps the text as small holes (erasing a group's box could cut a wall it touches);
  // a room is the free component that surrounds its number.
  const cv::Mat& walls = ink;
  cv::Mat free_labels = std::move(labels), fstats;  // the strokes' labels are done with: reuse the buffer
  const int nfree = LabelComponents(walls == 0, 4, free_labels, fstats);
  auto surrounding = [&](const Group& g) {
    const int pad = static_cast<int>(0.3 * g.char_px) + 2;
    const cv::Rect r = (g.r + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & cv::Rect(0, 0, walls.cols, walls.rows);
    std::map<int, int> votes;
    for (int x = r.x; x < r.x + r.width; ++x) ++votes[free_labels.at<int>(r.y, x)], ++votes[free_labels.at<int>(r.y + r.height - 1, x)];
    for (int y = r.y; y < r.y + r.height; ++y) ++votes[free_labels.at<int>(y, r.x)], ++votes[free_labels.at<int>(y, r.x + r.width - 1)];
    votes.erase(0);
    int best = 0, n = 0;
    for (auto [l, c] : votes) {
      if (c > n) best = l, n = c;
    }
    return best;
  };
  // Landmarks in a space of their own (MEN, STAIRS, ELEVATOR...) get their door found like a room's,
  // but do not stop a space from being hallway (a sliding door leaves the lift open to the corridor).
  static const std::set<std::string> kCorridorWords = {"HALLWAY", "HALL", "CORRIDOR", "WALKWAY", "LOBBY",
                                                       "LOUNGE", "COURT", "MAJLIS", "ENTRANCE", "RECEPTION"};
  auto space_landmark = [&](const Read& rd) {
    return rd.t.kind == TextRead::Kind::kLandmark && rd.t.landmark != "EXIT" && !kCorridorWords.count(rd.t.landmark);
  };
  std::vector<int> rooms_in(nfree, 0), landmarks_in(nfree, 0);
  std::vector<int> room_comp(reads.size(), -1);
  for (size_t i = 0; i < reads.size(); ++i) {
    const bool room = reads[i].t.kind == TextRead::Kind::kRoom;
    if (!room && !space_landmark(reads[i])) continue;
    const int c = surrounding(reads[i].g);
    room_comp[i] = c;
    if (c > 0) ++(room ? rooms_in : landmarks_in)[c];
  }
  {
    // One stray "room number" read in the corridor (a misread symbol) would make the corridor a room
    // and cost every door on the plan. A free space holding one label but far larger than the rooms
    // that hold theirs (with enough rooms to tell) stays hallway space; its label keeps no door.
    std::vector<double> areas;
    for (int c = 1; c < nfree; ++c) {
      if (rooms_in[c] == 1) areas.push_back(fstats.at<int>(c, cv::CC_STAT_AREA));
    }
    if (areas.size() >= 6) {
      std::nth_element(areas.begin(), areas.begin() + areas.size() / 2, areas.end());
      const double median = areas[areas.size() / 2];
      for (int c = 1; c < nfree; ++c) {
        if (rooms_in[c] == 1 && fstats.at<int>(c, cv::CC_STAT_AREA) > 6.0 * median) rooms_in[c] = 0;
      }
    }
  }
  double char_px = 0;  // typical room-number height: the plan's own yardstick
  {
    std::vector<double> hs;
    for (const Read& rd : reads) {
      if (rd.t.kind == TextRead::Kind::kRoom) hs.push_back(rd.g.char_px);
    }
    if (!hs.empty()) {
      std::nth_element(hs.begin(), hs.begin() + hs.size() / 2, hs.end());
      char_px = hs[hs.size() / 2];
    }
  }
  std::vector<SchemaRoom> rooms;
  std::vector<int> room_read;
  std::vector<Eigen::Vector2d> hall_probes;  // input pixels, hallway space in front of each door
  cv::Mat swing_hall(walls.size(), CV_8UC1, cv::Scalar(0));  // sectors of doors opening outwards
  // Their parts clear of the room's wall by more than kLeafReachPx: the corridor space on the other
  // side of the leaf or arc (a corridor that opposite doors cut in two) is found from there.
  constexpr int kLeafReachPx = 3;
  cv::Mat swing_reach(walls.size(), CV_8UC1, cv::Scalar(0));
  std::map<int, Eigen::Vector2d> landmark_entry;  // read index -> entry, input pixels
  // Rooms first, then landmark spaces: a landmark whose space is where rooms' doors open (a lift
  // open to the corridor) is in the hallway and has no door of its own to find.
  std::vector<char> entered(nfree, 0);  // free spaces in front of a room's door
  std::vector<size_t> order;
  for (size_t i = 0; i < reads.size(); ++i) {
    if (reads[i].t.kind == TextRead::Kind::kRoom) order.push_back(i);
  }
  for (size_t i = 0; i < reads.size(); ++i) {
    if (space_landmark(reads[i])) order.push_back(i);
  }
  for (const size_t i : order) {
    const bool is_landmark = space_landmark(reads[i]);
    SchemaRoom room;
    room.label = reads[i].t.text;
    room.label_px = reads[i].t.centre_px;
    const int c = room_comp[i];
    if (c > 0 && (is_landmark ? rooms_in[c] == 0 && landmarks_in[c] == 1 && !entered[c] : rooms_in[c] == 1)) {
      const cv::Rect B(fstats.at<int>(c, 0), fstats.at<int>(c, 1), fstats.at<int>(c, 2), fstats.at<int>(c, 3));
      cv::Mat mine(B.size(), CV_8UC1), hallish(B.size(), CV_8UC1);
      std::vector<int> row_n(B.height, 0), col_n(B.width, 0);
      for (int y = 0; y < B.height; ++y) {
        const int* fl = free_labels.ptr<int>(B.y + y) + B.x;
        uchar* m = mine.ptr<uchar>(y);
        uchar* h = hallish.ptr<uchar>(y);
        for (int x = 0; x < B.width; ++x) {
          const int l = fl[x];
          m[x] = l == c ? 255 : 0;
          h[x] = (l > 0 && l != c && rooms_in[l] == 0) ? 255 : 0;
          if (l == c) ++row_n[y], ++col_n[x];
        }
      }
      // The room's core rectangle: without a door sector that bulges out into the corridor (a door
      // opening outwards belongs to the room's free space), i.e. rows and columns where the room is
      // less than half as wide as at its widest.
      const int max_r = *std::max_element(row_n.begin(), row_n.end());
      const int max_c = *std::max_element(col_n.begin(), col_n.end());
      int top = 0, bottom = B.height - 1, left = 0, right = B.width - 1;
      while (top < bottom && row_n[top] < 0.5 * max_r) ++top;
      while (bottom > top && row_n[bottom] < 0.5 * max_r) --bottom;
      while (left < right && col_n[left] < 0.5 * max_c) ++left;
      while (right > left && col_n[right] < 0.5 * max_c) --right;
      const cv::Rect core(left, top, right - left + 1, bottom - top + 1);
      // Candidate sectors: hallway space reaching into the core (a door opening into the room), or
      // room space outside the core (a door opening into the corridor). `inside` tells which.
      struct Sector {
        cv::Mat mask;  // B-sized
        cv::Rect ref;  // the rectangle whose side holds the wall, B pixels
        bool inside = true;
        double area = 0;
      };
      std::optional<Sector> chosen;
      auto consider = [&](const cv::Mat& m, const cv::Rect& ref, bool inside) {
        cv::Mat sl, ss;
        const int ns = LabelComponents(m, 4, sl, ss);
        for (int k = 1; k < ns; ++k) {
          const int w = ss.at<int>(k, 2), h = ss.at<int>(k, 3), a = ss.at<int>(k, 4);
          const int x0 = ss.at<int>(k, 0), y0 = ss.at<int>(k, 1);
          const double aspect = static_cast<double>(w) / h;
          const double fill = static_cast<double>(a) / (w * h);
          const bool touches = inside ? (x0 <= ref.x + 2 || y0 <= ref.y + 2 || x0 + w >= ref.x + ref.width - 2 ||
                                         y0 + h >= ref.y + ref.height - 2)
                                      : true;  // outside the core and part of the room: it touches it
          if (touches && std::max(w, h) >= 0.8 * char_px && std::max(w, h) <= 6 * char_px && aspect > 0.3 &&
              aspect < 3.3 && fill > 0.3 && fill < 0.97 && (!chosen || a > chosen->area)) {
            chosen = Sector{sl == k, ref, inside, static_cast<double>(a)};
          }
        }
      };
      {
        const cv::Rect in_core = core + cv::Point(1, 1) - cv::Size(2, 2);
        cv::Mat m(B.size(), CV_8UC1, cv::Scalar(0));
        if (in_core.width > 0 && in_core.height > 0) hallish(in_core).copyTo(m(in_core));
        consider(m, in_core, true);
      }
      if (!chosen) {
        cv::Mat m = mine.clone();
        m(core).setTo(0);
        consider(m, core, false);
      }
      if (chosen) {
        const cv::Mat& S = chosen->mask;
        const cv::Rect& R = chosen->ref;
        const bool inside = chosen->inside;
        // Signed depth of a pixel from side s of R: into R for an inward sector, away from it outwards.
        auto depth_of = [&](int s, int x, int y) {
          if (inside) return s == 0 ? x - R.x : s == 1 ? R.x + R.width - 1 - x : s == 2 ? y - R.y : R.y + R.height - 1 - y;
          return s == 0 ? R.x - 1 - x : s == 1 ? x - (R.x + R.width) : s == 2 ? R.y - 1 - y : y - (R.y + R.height);
        };
        const int strip = 3;
        int counts[4] = {0, 0, 0, 0};  // left, right, top, bottom
        for (int y = 0; y < B.height; ++y) {
          for (int x = 0; x < B.width; ++x) {
            if (!S.at<uchar>(y, x)) continue;
            for (int s = 0; s < 4; ++s) {
              const int d = depth_of(s, x, y);
              counts[s] += inside ? d < strip : d >= 0;
            }
          }
        }
        const int side = static_cast<int>(std::max_element(counts, counts + 4) - counts);
        const bool horizontal_wall = side >= 2;
        int lo = 1 << 30, hi = -1;
        std::vector<int> depth(horizontal_wall ? B.width : B.height, 0);
        for (int y = 0; y < B.height; ++y) {
          for (int x = 0; x < B.width; ++x) {
            if (!S.at<uchar>(y, x)) continue;
            const int d = depth_of(side, x, y);
            if (d < 0) continue;
            const int pos = horizontal_wall ? x : y;
            depth[pos] = std::max(depth[pos], d + 1);
            if (d < strip) lo = std::min(lo, pos), hi = std::max(hi, pos);
          }
        }
        if (hi >= lo) {
          // Image coordinate of the room's inner wall face on that side, and the outward normal.
          const double face = side == 0 ? B.x + R.x - 1 : side == 1 ? B.x + R.x + R.width
                            : side == 2 ? B.y + R.y - 1 : B.y + R.y + R.height;
          const double org = horizontal_wall ? B.x : B.y;
          const cv::Point2d normal = side == 0 ? cv::Point2d(-1, 0) : side == 1 ? cv::Point2d(1, 0)
                                   : side == 2 ? cv::Point2d(0, -1) : cv::Point2d(0, 1);
          // Wall thickness beside the gap: from the face to the next large free space.
          int thick = 0;
          {
            const double beside = org + lo - 3;
            cv::Point2d p = horizontal_wall ? cv::Point2d(beside, face) : cv::Point2d(face, beside);
            for (int s = 0; s < 4 * char_px + 8; ++s) {
              const cv::Point q(cvRound(p.x + normal.x * s), cvRound(p.y + normal.y * s));
              if (!cv::Rect(0, 0, walls.cols, walls.rows).contains(q)) break;
              // Ink, or the small pockets between the lines of a hatched double-line wall.
              const int l = free_labels.at<int>(q);
              if (l > 0 && fstats.at<int>(l, cv::CC_STAT_AREA) > char_px * char_px) break;
              ++thick;
            }
          }
          const double mid = org + (lo + hi) / 2.0;
          const cv::Point2d wall_pt = horizontal_wall ? cv::Point2d(mid, face) : cv::Point2d(face, mid);
          const cv::Point2d door = wall_pt + normal * (0.5 * std::max(thick - 1, 0));
          const bool hinge_lo = depth[lo] + depth[std::min(lo + 2, hi)] >= depth[hi] + depth[std::max(hi - 2, lo)];
          const double ph = org + (hinge_lo ? lo : hi), pl = org + (hinge_lo ? hi : lo);
          const cv::Point2d hinge = horizontal_wall ? cv::Point2d(ph, face) : cv::Point2d(face, ph);
          const cv::Point2d latch = horizontal_wall ? cv::Point2d(pl, face) : cv::Point2d(face, pl);
          // Anchor: ~0.7 m in front of the gap. A single leaf is ~0.9-1 m wide (0.73 of it); a double
          // door (sector deep at both ends) ~1.7 m.
          const double width = hi - lo + 1;
          const int dmax = *std::max_element(depth.begin() + lo, depth.begin() + hi + 1);
          const bool double_leaf = std::min(depth[lo], depth[hi]) > 0.6 * dmax && dmax > 0.3 * width;
          const double ahead = (double_leaf ? 0.41 : 0.73) * width;
          const cv::Point2d entry = door + normal * ahead;
          // The first hallway pixel in front of the door: marks the hallway space for the graph.
          cv::Point2d probe = entry;
          for (int s = 1; s < 4 * width; ++s) {
            const cv::Point q(cvRound(door.x + normal.x * s), cvRound(door.y + normal.y * s));
            if (!cv::Rect(0, 0, walls.cols, walls.rows).contains(q)) break;
            const int l = free_labels.at<int>(q);
            if (l > 0 && l != c && rooms_in[l] == 0) {
              probe = cv::Point2d(q) + normal * 2.0;
              if (!is_landmark) entered[l] = 1;
              break;
            }
          }
          hall_probes.push_back(ToE(to_input(probe)));
          if (!inside) {
            swing_hall(B) |= S;
            cv::Mat reach = swing_reach(B);
            for (int y = 0; y < B.height; ++y) {
              for (int x = 0; x < B.width; ++x) {
                if (S.at<uchar>(y, x) && depth_of(side, x, y) >= thick + kLeafReachPx) reach.at<uchar>(y, x) = 255;
              }
            }
          }
          room.door_px = ToE(to_input(door));
          room.entry_px = ToE(to_input(entry));
          DoorRead dr{room.label, *room.door_px, ToE(to_input(hinge)), ToE(to_input(latch)), *room.entry_px};
          dr.gap_px = width, dr.depth_px = dmax, dr.double_leaf = double_leaf, dr.inward = inside;
          // A door opening outwards: the sector's part in the wall's thickness is left out of the fit
          // (its jambs' corners lie near the circle and would widen it).
          cv::Mat swept = S.clone();
          if (!inside) {
            for (int y = 0; y < B.height; ++y) {
              for (int x = 0; x < B.width; ++x) {
                if (swept.at<uchar>(y, x) && depth_of(side, x, y) < thick) swept.at<uchar>(y, x) = 0;
              }
            }
          }
          const auto fit_start = Clock::now();
          const std::optional<SwingArc> arc = FitSwingArc(swept, walls(B));
          out.timings.swing_fits += Clock::now() - fit_start;
          if (arc) {
            dr.leaf_px = arc->radius_px, dr.arc_rms_px = arc->rms_px;
          }
          out.doors.push_back(dr);
          out.swings.push_back(dr);
        }
      }
    }
    if (is_landmark) {
      if (room.entry_px) landmark_entry[static_cast<int>(i)] = *room.entry_px;
      if (!out.doors.empty() && out.doors.back().room == room.label) out.doors.pop_back();
      continue;
    }
    rooms.push_back(room);
    room_read.push_back(static_cast<int>(i));
  }
  lap(out.timings.doors);

  // --- graph: hallway skeleton with anchors and landmarks as nodes --------------------------------
  Schema::Parts parts;
  parts.image_width = image.cols;
  parts.image_height = image.rows;
  out.scale_estimate = EstimateScale(out.swings, options_.door_leaf_m);
  out.scale_source = options_.scale_m_per_px > 0 ? ScaleSource::kUser
                     : out.scale_estimate.m_per_px > 0 ? ScaleSource::kDoors : ScaleSource::kNone;
  parts.scale_m_per_px = options_.scale_m_per_px > 0 ? options_.scale_m_per_px : out.scale_estimate.m_per_px;
  parts.rooms = rooms;
  std::vector<Eigen::Vector2d> landmark_key_px;  // where each landmark joins the hallway graph
  for (size_t i = 0; i < reads.size(); ++i) {
    const Read& rd = reads[i];
    if (rd.t.kind != TextRead::Kind::kLandmark) continue;
    // The label is the word as printed when it was read whole ("hall"), else the word it was read
    // as ("EXI" -> "EXIT"), so that a walker can name it.
    parts.landmarks.push_back({rd.t.landmark, Upper(rd.t.text) == rd.t.landmark ? rd.t.text : rd.t.landmark, rd.t.centre_px});
    const auto e = landmark_entry.find(static_cast<int>(i));
    landmark_key_px.push_back(e != landmark_entry.end() ? e->second : rd.t.centre_px);
  }
  const double f = std::clamp(std::round(std::max(char_px, 12.0) / 6.0), 1.0, 8.0);
  // Hallway space: free components that hold an anchor (or a landmark word) and no room number.
  std::vector<char> hallway(nfree, 0);
  auto mark = [&](const cv::Point2d& p_in, double radius) {
    const cv::Point2d p = apply(M, p_in.x, p_in.y);  // input -> working pixels
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        const cv::Point q(cvRound(p.x) + dx, cvRound(p.y) + dy);
        if (!cv::Rect(0, 0, walls.cols, walls.rows).contains(q)) continue;
        const int l = free_labels.at<int>(q);
        if (l > 0 && rooms_in[l] == 0) hallway[l] = 1;
      }
    }
  };
  for (const SchemaRoom& r : rooms) {
    if (r.entry_px) mark({r.entry_px->x(), r.entry_px->y()}, 1);
  }
  for (const Eigen::Vector2d& p : hall_probes) mark({p.x(), p.y()}, 1);
  {
    // Corridor space beyond a door's leaf or arc: free space without a room number or a landmark's
    // own space, within kLeafReachPx of a sector's part clear of the wall (so never across the room's
    // own wall), and not the outdoors around the building (space reaching the image border).
    cv::Mat touched;
    cv::dilate(swing_reach, touched, cv::getStructuringElement(cv::MORPH_RECT, {2 * kLeafReachPx + 1, 2 * kLeafReachPx + 1}));
    for (int y = 0; y < touched.rows; ++y) {
      const uchar* t = touched.ptr<uchar>(y);
      const int* fl = free_labels.ptr<int>(y);
      for (int x = 0; x < touched.cols; ++x) {
        const int l = fl[x];
        if (!t[x] || l <= 0 || hallway[l] || rooms_in[l] || landmarks_in[l]) continue;
        const int* st = fstats.ptr<int>(l);
        const bool border = st[0] == 0 || st[1] == 0 || st[0] + st[2] == walls.cols || st[1] + st[3] == walls.rows;
        if (!border) hallway[l] = 1;
      }
    }
  }
  // Words that name corridor space make their space hallway; a landmark in its own room (MEN,
  // STAIRS, ...) or outside (EXIT) does not: the graph must not run through it.
  for (const SchemaLandmark& l : parts.landmarks) {
    if (kCorridorWords.count(l.kind)) mark({l.px.x(), l.px.y()}, 1);
  }
  cv::Mat hall(walls.size(), CV_8UC1);
  for (int y = 0; y < hall.rows; ++y) {
    const int* fl = free_labels.ptr<int>(y);
    uchar* h = hall.ptr<uchar>(y);
    for (int x = 0; x < hall.cols; ++x) h[x] = hallway[fl[x]] && fl[x] > 0 ? 255 : 0;
  }
  // Doors that swing into the corridor: their swept sectors are walkable corridor space (opposite
  // doors would otherwise cut the corridor in two), and their thin leaf and arc lines are bridged.
  // The closing is confined to the sectors' surroundings: elsewhere it would also close a thin wall
  // between two hallway spaces (the corridor and a lift's open space behind it).
  hall |= swing_hall;
  {
    const cv::Mat k5 = cv::getStructuringElement(cv::MORPH_RECT, {5, 5});
    cv::Mat closed, near_swing;
    cv::morphologyEx(hall, closed, cv::MORPH_CLOSE, k5);
    cv::dilate(swing_hall, near_swing, k5);
    hall |= closed & near_swing;
  }
  cv::Mat hall_small;
  cv::resize(hall, hall_small, {}, 1.0 / f, 1.0 / f, cv::INTER_AREA);
  hall_small = hall_small >= 128;
  {
    // Fill small holes (furniture, stray marks) so that the skeleton does not loop around them.
    cv::Mat hl, hs;
    const int nh = LabelComponents(hall_small == 0, 4, hl, hs);
    const double max_hole = std::pow(3.0 * std::max(char_px, 12.0) / f, 2);
    std::vector<uchar> fill(nh, 0);
    for (int k = 1; k < nh; ++k) {
      const bool border = hs.at<int>(k, 0) == 0 || hs.at<int>(k, 1) == 0 ||
                          hs.at<int>(k, 0) + hs.at<int>(k, 2) == hall_small.cols ||
                          hs.at<int>(k, 1) + hs.at<int>(k, 3) == hall_small.rows;
      fill[k] = !border && hs.at<int>(k, 4) < max_hole;
    }
    for (int y = 0; y < hall_small.rows; ++y) {
      const int* l = hl.ptr<int>(y);
      uchar* h = hall_small.ptr<uchar>(y);
      for (int x = 0; x < hall_small.cols; ++x) {
        if (fill[l[x]]) h[x] = 255;
      }
    }
  }
  const cv::Mat skel = ThinZhangSuen(hall_small);
  std::vector<cv::Point2d> keys;  // in skeleton pixels: entries first, then landmarks
  auto to_small = [&](const Eigen::Vector2d& p_in) {
    const cv::Point2d w = apply(M, p_in.x(), p_in.y());
    return cv::Point2d((w.x + 0.5) / f - 0.5, (w.y + 0.5) / f - 0.5);
  };
  std::vector<int> key_room, key_landmark;
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (rooms[i].entry_px) keys.push_back(to_small(*rooms[i].entry_px)), key_room.push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < parts.landmarks.size(); ++i) {
    keys.push_back(to_small(landmark_key_px[i])), key_landmark.push_back(static_cast<int>(i));
  }
  std::vector<int> snapped;
  const SkeletonGraph sg = SkeletonToGraph(skel, keys, 1.5, 2.5 * std::max(char_px, 12.0) / f, &snapped);

  // Schema graph: skeleton nodes in use become hallway nodes; rooms, doors, entries, landmarks hang off.
  std::vector<int> used(sg.nodes.size(), 0);
  for (const auto& e : sg.edges) used[e.a] = used[e.b] = 1;
  for (int s : snapped) {
    if (s >= 0) used[s] = 1;
  }
  std::vector<int> id_of(sg.nodes.size(), -1);
  auto add = [&](NodeKind kind, const std::string& label, const Eigen::Vector2d& px) {
    const int id = static_cast<int>(parts.nodes.size());
    parts.nodes.push_back({id, kind, label, px});
    return id;
  };
  auto from_small = [&](const cv::Point2d& p) {
    return ToE(to_input({(p.x + 0.5) * f - 0.5, (p.y + 0.5) * f - 0.5}));
  };
  for (size_t k = 0; k < sg.nodes.size(); ++k) {
    if (used[k]) id_of[k] = add(NodeKind::kHallway, "", from_small(sg.nodes[k]));
  }
  for (const auto& e : sg.edges) parts.edges.push_back({id_of[e.a], id_of[e.b], e.length * f});
  {
    // Bridge short breaks in the hallway skeleton (door swings from both sides, a symbol touching the
    // corridor wall): join the closest nodes of two separate pieces when they are within a door width
    // or two, closest pairs first (Kruskal over pieces).
    const int n = static_cast<int>(parts.nodes.size());
    std::vector<int> piece(n);
    std::iota(piece.begin(), piece.end(), 0);
    std::function<int(int)> root = [&](int i) { return piece[i] == i ? i : piece[i] = root(piece[i]); };
    for (const SchemaEdge& e : parts.edges) piece[root(e.a)] = root(e.b);
    struct Pair {
      double d;
      int a, b;
    };
    std::vector<Pair> pairs;
    const double reach = 3.0 * std::max(char_px, 12.0);
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        const double d = (parts.nodes[a].px - parts.nodes[b].px).norm();
        if (d <= reach && root(a) != root(b)) pairs.push_back({d, a, b});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.d < y.d; });
    for (const Pair& p : pairs) {
      if (root(p.a) == root(p.b)) continue;
      piece[root(p.a)] = root(p.b);
      parts.edges.push_back({p.a, p.b, p.d});
    }
  }
  auto link = [&](int a, int b) {
    parts.edges.push_back({a, b, (parts.nodes[a].px - parts.nodes[b].px).norm()});
  };
  for (size_t i = 0; i < rooms.size(); ++i) {
    const int room_id = add(NodeKind::kRoom, rooms[i].label, rooms[i].label_px);
    if (!rooms[i].door_px) continue;
    const int door_id = add(NodeKind::kDoor, rooms[i].label, *rooms[i].door_px);
    link(room_id, door_id);
    const int entry_id = add(NodeKind::kHallway, rooms[i].label, *rooms[i].entry_px);
    link(door_id, entry_id);
    const auto it = std::find(key_room.begin(), key_room.end(), static_cast<int>(i));
    const int s = snapped[it - key_room.begin()];
    if (s >= 0) link(entry_id, id_of[s]);
  }
  for (size_t i = 0; i < parts.landmarks.size(); ++i) {
    const int lid = add(NodeKind::kLandmark, parts.landmarks[i].label, parts.landmarks[i].px);
    const int s = snapped[key_room.size() + i];
    if (s >= 0) link(lid, id_of[s]);
  }
  out.schema = Schema::Build(std::move(parts), "parsed plan");
  for (Read& rd : reads) out.texts.push_back(std::move(rd.t));
  lap(out.timings.graph);
  out.timings.total = Clock::now() - t0;
  return out;
}

cv::Mat DrawPlanOverlay(const cv::Mat& image, const PlanParse& parse) {
  cv::Mat out;
  const cv::Mat gray = ToGray(image);
  cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
  auto P = [](const Eigen::Vector2d& p) { return cv::Point(cvRound(p.x()), cvRound(p.y())); };
  const int th = std::max(1, std::min(out.cols, out.rows) / 400);
  for (const SchemaEdge& e : parse.schema.edges()) {
    cv::line(out, P(parse.schema.nodes()[e.a].px), P(parse.schema.nodes()[e.b].px), {200, 200, 0}, th);
  }
  for (const SchemaNode& n : parse.schema.nodes()) {
    if (n.kind == NodeKind::kHallway) cv::circle(out, P(n.px), 2 * th, {200, 200, 0}, -1);
  }
  for (const TextRead& t : parse.texts) {
    std::vector<cv::Point> poly;
    for (const auto& c : t.box_px) poly.push_back(c);
    const cv::Scalar colour = t.kind == TextRead::Kind::kRoom       ? cv::Scalar(0, 170, 0)
                              : t.kind == TextRead::Kind::kLandmark ? cv::Scalar(220, 80, 0)
                                                                    : cv::Scalar(170, 170, 170);
    cv::polylines(out, poly, true, colour, th);
    if (t.kind != TextRead::Kind::kOther) {
      cv::putText(out, t.kind == TextRead::Kind::kRoom ? t.text : t.landmark, poly[0] + cv::Point(0, -3),
                  cv::FONT_HERSHEY_SIMPLEX, 0.5 * th, colour, th);
    }
  }
  for (const DoorRead& d : parse.doors) {
    cv::line(out, P(d.hinge_px), P(d.latch_px), {0, 0, 230}, 2 * th);
    cv::circle(out, P(d.hinge_px), 3 * th, {200, 0, 200}, -1);
    cv::circle(out, P(d.entry_px), 3 * th, {0, 140, 255}, -1);
    cv::line(out, P(d.door_px), P(d.entry_px), {0, 140, 255}, th);
  }
  return out;
}

}  // namespace navstack
