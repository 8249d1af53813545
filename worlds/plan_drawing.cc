#include "worlds/plan_drawing.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/freetype.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace worlds::plan_internal {
namespace {

constexpr const char* kFontDir = "/usr/share/fonts/truetype/dejavu/";
const cv::Scalar kInk(25, 25, 25);
constexpr int kShift = 4;  // sub-pixel bits for anti-aliased lines and arcs
constexpr double kOne = 1 << kShift;

double Uniform(std::mt19937& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
int UniformInt(std::mt19937& rng, int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }

cv::Point Fixed(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * kOne)), static_cast<int>(std::lround(p.y() * kOne))};
}

void Line(cv::Mat& img, const Eigen::Vector2d& a, const Eigen::Vector2d& b, int thickness = 1,
          const cv::Scalar& color = kInk) {
  cv::line(img, Fixed(a), Fixed(b), color, thickness, cv::LINE_AA, kShift);
}

double AngleDeg(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()) * 180.0 / M_PI; }

// Quarter arc centred at c of radius r from direction u to direction v (90 degrees apart).
void Arc(cv::Mat& img, const Eigen::Vector2d& c, double r, const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  const double a0 = AngleDeg(u);
  double delta = AngleDeg(v) - a0;
  while (delta > 180) delta -= 360;
  while (delta <= -180) delta += 360;
  const int ri = static_cast<int>(std::lround(r * kOne));
  cv::ellipse(img, Fixed(c), {ri, ri}, 0, std::min(a0, a0 + delta), std::max(a0, a0 + delta), kInk, 1, cv::LINE_AA,
              kShift);
}

// TrueType text as a tight ink patch (CV_8U, 255 = paper) so its centre is known exactly.
class TextPainter {
 public:
  explicit TextPainter(const std::string& font_file) {
    if (!std::filesystem::is_regular_file(font_file)) {
      throw wf::EnvironmentError(font_file + ": font not found (install fonts-dejavu-core)");
    }
    ft_ = cv::freetype::createFreeType2();
    ft_->loadFontData(font_file, 0);
  }

  cv::Mat Render(const std::string& text, int height) const {
    int baseline = 0;
    const cv::Size size = ft_->getTextSize(text, height, -1, &baseline);
    cv::Mat patch(size.height + baseline + 2 * height, size.width + 2 * height, CV_8UC3, cv::Scalar::all(255));
    ft_->putText(patch, text, {height, height + size.height}, height, cv::Scalar::all(0), -1, cv::LINE_AA, true);
    cv::Mat gray;
    cv::cvtColor(patch, gray, cv::COLOR_BGR2GRAY);
    cv::Mat ink = gray < 250;
    const cv::Rect box = cv::boundingRect(ink);
    WF_DEMAND(box.area() > 0);
    // Darken the ink to the plan's ink colour.
    cv::Mat out = gray(box).clone();
    out.convertTo(out, CV_8U, (255.0 - kInk[0]) / 255.0, kInk[0]);
    return out;
  }

 private:
  cv::Ptr<cv::freetype::FreeType2> ft_;
};

// Pastes an ink patch with its top-left at tl (darker wins); returns the ink centre in image pixels.
Eigen::Vector2d Paste(cv::Mat& img, const cv::Mat& patch, const cv::Point& tl) {
  const cv::Rect r(tl, patch.size());
  WF_DEMAND((r & cv::Rect(0, 0, img.cols, img.rows)) == r);
  cv::Mat patch3;
  cv::cvtColor(patch, patch3, cv::COLOR_GRAY2BGR);
  cv::Mat roi = img(r);
  cv::min(roi, patch3, roi);
  return {tl.x + 0.5 * (patch.cols - 1), tl.y + 0.5 * (patch.rows - 1)};
}

struct RectD {
  double x0, y0, x1, y1;
  bool Intersects(const RectD& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// Top-left for a patch of `size` whose centre goes as near `desired` as the region allows, avoiding
// `avoid`; candidates are tried in order, the last one is taken if none is free.
cv::Point Place(const RectD& region, cv::Size size, const std::vector<Eigen::Vector2d>& desired,
                const std::vector<RectD>& avoid) {
  cv::Point best;
  for (size_t i = 0; i < desired.size(); ++i) {
    double cx = std::clamp(desired[i].x(), region.x0 + 0.5 * size.width, region.x1 - 0.5 * size.width);
    double cy = std::clamp(desired[i].y(), region.y0 + 0.5 * size.height, region.y1 - 0.5 * size.height);
    best = {static_cast<int>(std::lround(cx - 0.5 * size.width)), static_cast<int>(std::lround(cy - 0.5 * size.height))};
    const RectD box{double(best.x), double(best.y), double(best.x + size.width), double(best.y + size.height)};
    bool free = true;
    for (const RectD& a : avoid) free = free && !box.Intersects(a);
    if (free) return best;
  }
  return best;
}

// The local frame of a space seen from its door: origin at the door wall's centre line, `along` the
// wall, `in` into the space, with the space's extents along both.
struct SpaceFrame {
  Eigen::Vector2d origin, along, in;
  double len, depth;
  Eigen::Vector2d At(double u, double v) const { return origin + u * along + v * in; }
};

SpaceFrame FrameOf(const Box& b, const DoorSpec& d) {
  SpaceFrame f;
  f.in = d.into.cast<double>();
  f.along = {std::abs(f.in.y()), std::abs(f.in.x())};
  if (f.in.y() > 0) f.origin = {double(b.x0), double(b.y0)};
  if (f.in.y() < 0) f.origin = {double(b.x0), double(b.y1)};
  if (f.in.x() > 0) f.origin = {double(b.x0), double(b.y0)};
  if (f.in.x() < 0) f.origin = {double(b.x1), double(b.y0)};
  f.len = f.along.x() != 0 ? b.x1 - b.x0 : b.y1 - b.y0;
  f.depth = f.in.x() != 0 ? b.x1 - b.x0 : b.y1 - b.y0;
  return f;
}

RectD FrameRect(const SpaceFrame& f, double u0, double v0, double u1, double v1) {
  const Eigen::Vector2d a = f.At(u0, v0), b = f.At(u1, v1);
  return {std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()), std::max(a.y(), b.y())};
}

void DrawDoor(cv::Mat& img, const DoorSpec& d) {
  const Eigen::Vector2d h = d.hinge.cast<double>(), l = d.latch.cast<double>();
  const Eigen::Vector2d into = d.into.cast<double>();
  const double half_t = 0.5 * d.thickness_px;
  const Eigen::Vector2d across = (l - h).normalized();
  const double width = (l - h).norm();
  if (d.opening == DoorOpening::kSliding) {
    const Eigen::Vector2d off = into * (half_t + 1.5);
    Line(img, h + off, h + off + across * (0.55 * width), 2);
    const Eigen::Vector2d off2 = into * (half_t + 3.5);
    Line(img, l + off2, l + off2 - across * (0.55 * width), 2);
    return;
  }
  const Eigen::Vector2d n = d.opening == DoorOpening::kIntoCorridor ? -into : into;
  auto leaf = [&](const Eigen::Vector2d& hinge, const Eigen::Vector2d& to_latch, double r) {
    const Eigen::Vector2d c = hinge + n * half_t;
    Line(img, c, c + n * r, 2);
    Arc(img, c, r, n, to_latch);
  };
  if (d.double_leaf) {
    leaf(h, across, 0.5 * width);
    leaf(l, -across, 0.5 * width);
  } else {
    leaf(h, across, width);
  }
}

// The part of a door's swing inside the space (to keep labels off it), or an empty list.
std::vector<RectD> SwingArea(const DoorSpec& d, double margin) {
  if (d.opening == DoorOpening::kIntoCorridor) return {};
  const Eigen::Vector2d h = d.hinge.cast<double>(), l = d.latch.cast<double>();
  const double r = d.opening == DoorOpening::kSliding ? 6.0 : d.double_leaf ? 0.5 * (l - h).norm() : (l - h).norm();
  const Eigen::Vector2d far = h + d.into.cast<double>() * (r + 0.5 * d.thickness_px);
  const Eigen::Vector2d q = l + d.into.cast<double>() * (r + 0.5 * d.thickness_px);
  return {RectD{std::min({h.x(), l.x(), far.x(), q.x()}) - margin, std::min({h.y(), l.y(), far.y(), q.y()}) - margin,
                std::max({h.x(), l.x(), far.x(), q.x()}) + margin, std::max({h.y(), l.y(), far.y(), q.y()}) + margin}};
}

void DrawWalls(cv::Mat& img, const std::vector<WallSegment>& walls, bool double_walls, int hatch_period) {
  cv::Mat mask(img.size(), CV_8U, cv::Scalar(0));
  for (const WallSegment& w : walls) {
    const Eigen::Vector2d d = (w.p1_px - w.p0_px).normalized();
    const Eigen::Vector2d n(-d.y(), d.x());
    const Eigen::Vector2d a = w.p0_px + n * (0.5 * w.thickness_px), b = w.p1_px - n * (0.5 * w.thickness_px);
    const int x0 = static_cast<int>(std::ceil(std::min(a.x(), b.x()) - 1e-9));
    const int x1 = static_cast<int>(std::floor(std::max(a.x(), b.x()) + 1e-9));
    const int y0 = static_cast<int>(std::ceil(std::min(a.y(), b.y()) - 1e-9));
    const int y1 = static_cast<int>(std::floor(std::max(a.y(), b.y()) + 1e-9));
    mask(cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1)).setTo(255);
  }
  if (!double_walls) {
    img.setTo(kInk, mask);
    return;
  }
  // Double thin lines: the outline of the wall union, hatched inside.
  cv::Mat inner;
  cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::Mat outline = mask & ~inner;
  for (int y = 0; y < img.rows; ++y) {
    const uint8_t* in = inner.ptr<uint8_t>(y);
    cv::Vec3b* px = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (in[x] && (x + y) % hatch_period == 0) px[x] = cv::Vec3b(90, 90, 90);
    }
  }
  img.setTo(kInk, outline);
}

void DrawStairs(cv::Mat& img, const SpaceFrame& f, double v0, double inset, double tread) {
  const double v1 = f.depth - inset;
  const double u0 = inset, u1 = f.len - inset, um = 0.5 * (u0 + u1);
  for (double v = v0; v <= v1; v += tread) Line(img, f.At(u0, v), f.At(u1, v), 1);
  Line(img, f.At(um, v0), f.At(um, v1), 1);
  Line(img, f.At(u0, v0), f.At(u1, v0), 1);
  // Arrow up the left flight.
  const double ua = 0.5 * (u0 + um);
  Line(img, f.At(ua, v1 - tread), f.At(ua, v0 + tread), 1);
  Line(img, f.At(ua, v0 + tread), f.At(ua - 0.25 * (um - u0), v0 + 2.5 * tread), 1);
  Line(img, f.At(ua, v0 + tread), f.At(ua + 0.25 * (um - u0), v0 + 2.5 * tread), 1);
}

void DrawElevator(cv::Mat& img, const SpaceFrame& f, double v0, double inset) {
  const double v1 = f.depth - inset, u0 = inset, u1 = f.len - inset;
  const RectD r = FrameRect(f, u0, v0, u1, v1);
  const Eigen::Vector2d a(r.x0, r.y0), b(r.x1, r.y0), c(r.x1, r.y1), d(r.x0, r.y1);
  Line(img, a, b), Line(img, b, c), Line(img, c, d), Line(img, d, a);
  Line(img, a, c), Line(img, b, d);
}

void DrawToilets(cv::Mat& img, const SpaceFrame& f, double inset, double px_per_m) {
  const double v_back = f.depth - inset;
  const double stall = 0.9 * px_per_m;
  const int count = std::max(1, std::min(3, static_cast<int>((f.len - 2 * inset) / stall)));
  const double u_start = 0.5 * (f.len - count * stall);
  for (int i = 0; i < count; ++i) {
    const double uc = u_start + (i + 0.5) * stall;
    // Tank against the back wall and the bowl in front of it.
    const RectD tank = FrameRect(f, uc - 0.22 * px_per_m, v_back - 0.2 * px_per_m, uc + 0.22 * px_per_m, v_back);
    cv::rectangle(img, Fixed({tank.x0, tank.y0}), Fixed({tank.x1, tank.y1}), kInk, 1, cv::LINE_AA, kShift);
    const Eigen::Vector2d bowl = f.At(uc, v_back - 0.45 * px_per_m);
    const double ru = 0.17 * px_per_m, rv = 0.25 * px_per_m;
    const cv::Size axes = f.along.x() != 0 ? cv::Size(std::lround(ru * kOne), std::lround(rv * kOne))
                                           : cv::Size(std::lround(rv * kOne), std::lround(ru * kOne));
    cv::ellipse(img, Fixed(bowl), axes, 0, 0, 360, kInk, 1, cv::LINE_AA, kShift);
    if (i > 0) Line(img, f.At(uc - 0.5 * stall, v_back), f.At(uc - 0.5 * stall, v_back - 1.4 * px_per_m), 1);
  }
}

}  // namespace

cv::Mat DrawPlan(const Layout& layout, bool double_walls, int floor, std::mt19937& rng, PlanTruth& truth) {
  (void)floor;
  cv::Mat img(layout.height, layout.width, CV_8UC3, cv::Scalar::all(255));
  const double px_per_m = 1.0 / layout.scale_m_per_px;
  DrawWalls(img, truth.walls, double_walls, std::max(3, static_cast<int>(std::lround(0.2 * px_per_m))));
  for (const DoorSpec& d : layout.doors) DrawDoor(img, d);

  static const char* kFonts[] = {"DejaVuSans.ttf", "DejaVuSansCondensed.ttf", "DejaVuSans.ttf", "DejaVuSans-Bold.ttf"};
  const TextPainter room_font(std::string(kFontDir) + kFonts[UniformInt(rng, 0, 3)]);
  const TextPainter landmark_font(std::string(kFontDir) + "DejaVuSans-Bold.ttf");
  const int text_px = std::clamp(static_cast<int>(std::lround(Uniform(rng, 0.9, 1.1) * px_per_m)), 12, 64);
  const double margin = 0.4 * px_per_m;

  std::map<std::string, size_t> room_index;
  for (size_t i = 0; i < truth.rooms.size(); ++i) room_index[truth.rooms[i].label] = i;

  for (const Space& s : layout.spaces) {
    if (s.kind == SpaceKind::kVestibule || s.kind == SpaceKind::kBlank) continue;  // no label, no door
    const DoorSpec& d = layout.doors[s.door];
    const SpaceFrame f = FrameOf(s.box, d);
    const double inset = 0.5 * layout.interior_px + 2.0;
    const double leaf = d.double_leaf ? 0.5 * (d.latch - d.hinge).cast<double>().norm()
                                      : (d.latch - d.hinge).cast<double>().norm();
    const double swing_in = d.opening == DoorOpening::kIntoRoom ? leaf : 0.0;
    const std::string text = s.kind == SpaceKind::kRoom ? s.label : LandmarkName(s.kind);
    const TextPainter& painter = s.kind == SpaceKind::kRoom ? room_font : landmark_font;
    int height = s.kind == SpaceKind::kRoom ? text_px : static_cast<int>(0.85 * text_px);
    cv::Mat patch = painter.Render(text, height);
    // Where text may go: the whole room, or for a landmark the part in front of its symbol.
    double text_depth = f.depth;
    if (s.kind != SpaceKind::kRoom) {
      const double extent_n = f.in.x() != 0 ? patch.cols : patch.rows;
      text_depth = std::clamp(swing_in + 0.5 * d.thickness_px + 2 * margin + extent_n, 0.4 * f.depth,
                              f.depth - 1.3 * px_per_m);
      const double sym_v0 = text_depth + 0.1 * px_per_m;
      if (s.kind == SpaceKind::kStairs) DrawStairs(img, f, sym_v0, inset + 2, 0.28 * px_per_m);
      if (s.kind == SpaceKind::kElevator) DrawElevator(img, f, sym_v0, inset + 0.2 * px_per_m);
      if (s.kind == SpaceKind::kMen || s.kind == SpaceKind::kWomen) DrawToilets(img, f, inset + 1, px_per_m);
    }
    const RectD region = FrameRect(f, inset, inset, f.len - inset, text_depth - (s.kind == SpaceKind::kRoom ? inset : 0));
    while (height > 8 && (patch.cols > region.x1 - region.x0 - 2 || patch.rows > region.y1 - region.y0 - 2)) {
      height -= 1;
      patch = painter.Render(text, height);
    }
    const Eigen::Vector2d door_c = 0.5 * (d.hinge + d.latch).cast<double>();
    const Eigen::Vector2d in = f.in;
    const double extent = in.x() != 0 ? patch.cols : patch.rows;
    const double clearance = swing_in + 0.5 * d.thickness_px + margin;
    Eigen::Vector2d desired = door_c + in * (clearance + 0.5 * extent);
    const Eigen::Vector2d centre = s.box.Centre();
    desired += f.along * ((centre - door_c).dot(f.along) * 0.35);
    const Eigen::Vector2d deeper = desired + in * (0.6 * px_per_m);
    const std::vector<Eigen::Vector2d> candidates = {desired, deeper, door_c + in * (0.5 * f.depth), centre};
    const cv::Point tl = Place(region, patch.size(), candidates, SwingArea(d, 2.0));
    const Eigen::Vector2d ink_centre = Paste(img, patch, tl);
    if (s.kind == SpaceKind::kRoom) {
      truth.rooms[room_index.at(s.label)].label_px = ink_centre;
    } else {
      truth.landmarks.push_back({text, text, ink_centre, s.door});
    }
  }

  // EXIT: boxed, outside the building beyond each exit door.
  for (size_t i = 0; i < layout.doors.size(); ++i) {
    const DoorSpec& d = layout.doors[i];
    if (!d.exit) continue;
    const cv::Mat patch = landmark_font.Render("EXIT", static_cast<int>(0.85 * text_px));
    const Eigen::Vector2d out = d.into.cast<double>();
    const double leaf = d.double_leaf ? 0.5 * (d.latch - d.hinge).cast<double>().norm()
                                      : (d.latch - d.hinge).cast<double>().norm();
    const double extent = out.x() != 0 ? patch.cols : patch.rows;
    const Eigen::Vector2d c = 0.5 * (d.hinge + d.latch).cast<double>() + out * (0.5 * d.thickness_px + leaf +
                                                                                0.4 * px_per_m + 0.5 * extent);
    const RectD region{6.0, 6.0, img.cols - 7.0, img.rows - 7.0};
    const cv::Point tl = Place(region, patch.size(), {c}, {});
    const Eigen::Vector2d ink_centre = Paste(img, patch, tl);
    cv::rectangle(img, cv::Rect(tl.x - 4, tl.y - 4, patch.cols + 8, patch.rows + 8), kInk, 1, cv::LINE_AA);
    truth.landmarks.push_back({"EXIT", "EXIT", ink_centre, static_cast<int>(i)});
  }
  return img;
}

cv::Mat MakeSnapshot(const cv::Mat& clean, int floor, double scale_m_per_px, std::mt19937& rng,
                     Eigen::Matrix3d* H_snapshot_plan) {
  // The poster: paper, frame, title, plan, legend with a scale bar and a north arrow.
  const int side = 60, top = 110, bottom = 90;
  const cv::Scalar paper(Uniform(rng, 225, 240), Uniform(rng, 232, 245), Uniform(rng, 238, 250));
  cv::Mat poster(clean.rows + top + bottom, clean.cols + 2 * side, CV_8UC3, paper);
  {
    cv::Mat roi = poster(cv::Rect(side, top, clean.cols, clean.rows));
    cv::min(roi, clean, roi);
  }
  cv::rectangle(poster, cv::Rect(18, 18, poster.cols - 36, poster.rows - 36), kInk, 4, cv::LINE_AA);
  cv::rectangle(poster, cv::Rect(28, 28, poster.cols - 56, poster.rows - 56), kInk, 1, cv::LINE_AA);
  const TextPainter bold(std::string(kFontDir) + "DejaVuSans-Bold.ttf");
  const TextPainter regular(std::string(kFontDir) + "DejaVuSans.ttf");
  Paste(poster, bold.Render("LEVEL " + std::to_string(floor) + " FLOOR PLAN", 34), {side, 48});
  const int bar_px = static_cast<int>(std::lround(5.0 / scale_m_per_px));
  const int by = poster.rows - bottom + 30;
  for (int i = 0; i < 4; ++i) {
    const cv::Rect r(side + i * bar_px / 4, by, bar_px / 4, 10);
    if (i % 2 == 0) cv::rectangle(poster, r, kInk, cv::FILLED);
    cv::rectangle(poster, r, kInk, 1);
  }
  Paste(poster, regular.Render("0", 16), {side - 4, by + 16});
  Paste(poster, regular.Render("5 m", 16), {side + bar_px - 8, by + 16});
  const cv::Point na(poster.cols - side - 30, by - 20);
  std::vector<cv::Point> arrow = {{na.x, na.y}, {na.x - 10, na.y + 30}, {na.x, na.y + 22}, {na.x + 10, na.y + 30}};
  cv::fillConvexPoly(poster, arrow, kInk, cv::LINE_AA);
  Paste(poster, bold.Render("N", 18), {na.x - 6, na.y + 34});

  // The camera: small scale change, rotation and perspective, onto a wall background.
  const double s = Uniform(rng, 0.85, 1.0);
  const double theta = Uniform(rng, -4.0, 4.0) * M_PI / 180.0;
  const double W = poster.cols, H = poster.rows;
  const cv::Point2f c(0.5f * W, 0.5f * H);
  std::vector<cv::Point2f> src = {{0, 0}, {float(W - 1), 0}, {float(W - 1), float(H - 1)}, {0, float(H - 1)}};
  std::vector<cv::Point2f> dst;
  for (const cv::Point2f& p : src) {
    const double x = p.x - c.x, y = p.y - c.y;
    const double jx = Uniform(rng, -0.03, 0.03) * W, jy = Uniform(rng, -0.03, 0.03) * H;
    dst.push_back({float(s * (std::cos(theta) * x - std::sin(theta) * y) + jx),
                   float(s * (std::sin(theta) * x + std::cos(theta) * y) + jy)});
  }
  float minx = 1e9f, miny = 1e9f, maxx = -1e9f, maxy = -1e9f;
  for (const cv::Point2f& p : dst) minx = std::min(minx, p.x), miny = std::min(miny, p.y), maxx = std::max(maxx, p.x), maxy = std::max(maxy, p.y);
  const float border = 0.04f * static_cast<float>(std::max(W, H));
  for (cv::Point2f& p : dst) p += cv::Point2f(border - minx, border - miny);
  const cv::Size photo_size(static_cast<int>(maxx - minx + 2 * border), static_cast<int>(maxy - miny + 2 * border));
  const cv::Mat Hp = cv::getPerspectiveTransform(src, dst);
  const cv::Scalar wall(Uniform(rng, 140, 190), Uniform(rng, 150, 195), Uniform(rng, 160, 200));
  cv::Mat photo(photo_size, CV_8UC3, wall);
  cv::warpPerspective(poster, photo, Hp, photo_size, cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);

  // Uneven lighting (a gradient and a vignette) with a colour cast, blur, sensor noise. Kept in 8 bits:
  // large float images cost more in page faults than in arithmetic.
  const double gx = Uniform(rng, -0.25, 0.25), gy = Uniform(rng, -0.25, 0.25), vig = Uniform(rng, 0.1, 0.35);
  const double base = Uniform(rng, 0.85, 1.0);
  const double tint[3] = {Uniform(rng, 0.88, 1.0), Uniform(rng, 0.95, 1.0), 1.0};
  cv::Mat gain_small(std::max(2, photo.rows / 8), std::max(2, photo.cols / 8), CV_8UC3);
  for (int y = 0; y < gain_small.rows; ++y) {
    const double ny = (y + 0.5) / gain_small.rows - 0.5;
    for (int x = 0; x < gain_small.cols; ++x) {
      const double nx = (x + 0.5) / gain_small.cols - 0.5;
      const double g = base + gx * nx + gy * ny - vig * (nx * nx + ny * ny);
      for (int k = 0; k < 3; ++k) gain_small.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<uchar>(255.0 * g * tint[k]);
    }
  }
  cv::Mat gain;
  cv::resize(gain_small, gain, photo.size(), 0, 0, cv::INTER_LINEAR);
  cv::multiply(photo, gain, photo, 1.0 / 255.0);
  cv::GaussianBlur(photo, photo, cv::Size(0, 0), Uniform(rng, 0.6, 1.2));
  // Uniform noise of about the spread of Gaussian sensor noise (cv::RNG's normal fill is far slower).
  const int spread = UniformInt(rng, 3, 6);
  cv::Mat noise(photo.size(), CV_8UC3);
  cv::RNG cv_rng(static_cast<uint64_t>(rng()) << 32 | rng());
  cv_rng.fill(noise, cv::RNG::UNIFORM, 0, 2 * spread + 1);
  cv::add(photo, noise, photo);
  cv::subtract(photo, cv::Scalar::all(spread), photo);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", photo, jpeg, {cv::IMWRITE_JPEG_QUALITY, UniformInt(rng, 65, 75)});
  cv::Mat out = cv::imdecode(jpeg, cv::IMREAD_COLOR);

  Eigen::Matrix3d Hpe;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) Hpe(r, k) = Hp.at<double>(r, k);
  }
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 2) = side;
  T(1, 2) = top;
  *H_snapshot_plan = Hpe * T;
  return out;
}

}  // namespace worlds::plan_internal
