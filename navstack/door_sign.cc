#include "navstack/door_sign.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

#include "belt_model/belt_geometry.h"
#include "common/error.h"
#include "common/text.h"
#include "navstack/localization/sign_landmarks.h"
#include "navstack/quad_corners.h"

namespace navstack {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Grey levels (of a plate stretched to 0-255) between text and plate, below which there is no text.
constexpr float kMinTextContrast = 60.0f;

template <typename T>
void RequireRange(T v, T lo, T hi, const std::string& field) {
  if (!(v >= lo && v <= hi)) {
    throw wf::InputError(field + " = " + std::to_string(v) + ": must be in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
  }
}

double Dist(const cv::Point2f& a, const cv::Point2f& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

void DoorSignReaderOptions::Validate() const {
  RequireRange(min_plate_height_px, 6, 1000, "door_sign.reader.min_plate_height_px");
  RequireRange(min_plate_aspect, 0.5, 5.0, "door_sign.reader.min_plate_aspect");
  RequireRange(max_image_aspect, 1e-3, 10.0, "door_sign.reader.max_image_aspect");
  RequireRange(min_image_aspect, 1e-3, max_image_aspect, "door_sign.reader.min_image_aspect");
  RequireRange(read_height_px, 24, 256, "door_sign.reader.read_height_px");
  RequireRange(max_plates, 1, 32, "door_sign.reader.max_plates");
  RequireRange(find_max_side_px, 320, 8192, "door_sign.reader.find_max_side_px");
  RequireRange(max_text_lines, 0, 32, "door_sign.reader.max_text_lines");
  RequireRange(min_confidence, 0.0f, 100.0f, "door_sign.reader.min_confidence");
  ocr.Validate();
}

DoorSignReader::DoorSignReader(const DoorSignReaderOptions& options) : options_(options) {
  options_.Validate();
  text_ = std::make_unique<TextReader>(options_.ocr);
}

DoorSignReader::~DoorSignReader() = default;

namespace {

struct Candidate {
  std::array<cv::Point2f, 4> corners;  // in the working image
  cv::Rect box;
  double area = 0;
  bool text_only = false;  // a line of characters with no plate outline found around it
};

// Plate candidates in `gray` (one polarity: plates lighter than what rings them). Dark pixels
// relative to their neighbourhood are the plate's border ring and its text, whatever the lighting;
// the ring's inside is a hole of the ring's component (RETR_CCOMP's second level). A plate without a
// ring of its own is ringed all the same by the wall's pixels beside its edge, which are darker than
// their neighbourhood's mean (the plate is in it). Where the wall beside an oblique plate is as dark
// as its border, the thin ring breaks: a second pass looks for the holes of the mask closed by one
// pixel. Where the wall is as dark as the border (its far edge, seen obliquely, under a pixel wide),
// the plate's inside is found instead as a blob brighter than its wider neighbourhood, its text holes
// in it.
void FindLightPlates(const cv::Mat& gray, const DoorSignReaderOptions& o, std::vector<Candidate>* out) {
  cv::Mat dark, closed, bright;
  cv::adaptiveThreshold(gray, dark, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, 15, 12);
  cv::morphologyEx(dark, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::adaptiveThreshold(gray, bright, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY, 51, -25);
  const double min_h = o.min_plate_height_px;
  for (const cv::Mat& mask : {dark, closed, bright}) {
    const bool holes = mask.data != bright.data;
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hierarchy;
    cv::findContours(mask, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
    for (size_t i = 0; i < contours.size(); ++i) {
      if (holes != (hierarchy[i][3] >= 0)) continue;  // holes of the dark masks, blobs of the bright
      const cv::Rect box = cv::boundingRect(contours[i]);
      if (box.height < min_h) continue;
      const double aspect = static_cast<double>(box.width) / box.height;
      if (aspect < o.min_image_aspect || aspect > o.max_image_aspect) continue;
      // Text touching the border notches the hole: its hull is the plate's inside.
      std::vector<cv::Point> hull, quad;
      cv::convexHull(contours[i], hull);
      const double hull_area = cv::contourArea(hull);
      if (hull_area <= 0 || cv::contourArea(contours[i]) < 0.7 * hull_area) continue;
      cv::approxPolyDP(hull, quad, 0.04 * cv::arcLength(hull, true), true);
      if (quad.size() != 4 || !cv::isContourConvex(quad)) continue;
      const double area = cv::contourArea(quad);
      if (area < 0.6 * box.area()) continue;  // a plate seen from the side is a trapezoid, not a wedge
      out->push_back({OrderQuadCorners(quad), box, area});
    }
  }
}

// Lines of characters in `gray` (dark text, one polarity) that no plate outline was found around:
// numbers painted on a door, a plate as pale as its wall. Characters are the dark mask's components
// of a character's proportions; neighbours of a like height, side by side on one line, chain into a
// line; a line of two or more is a candidate, its box widened by a margin.
// Dark components of a character's proportions in `gray` (dark text, one polarity), 4 px tall and up.
void FindCharacters(const cv::Mat& gray, std::vector<cv::Rect>* out) {
  cv::Mat dark, labels, stats, centroids;
  cv::adaptiveThreshold(gray, dark, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, 25, 15);
  const int n = cv::connectedComponentsWithStats(dark, labels, stats, centroids, 8, CV_32S);
  const int max_h = gray.rows * 3 / 5;
  for (int i = 1; i < n; ++i) {
    const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const double fill = static_cast<double>(stats.at<int>(i, cv::CC_STAT_AREA)) / r.area();
    const double aspect = static_cast<double>(r.width) / r.height;
    if (r.height < 4 || r.height > max_h || aspect < 0.12 || aspect > 1.2 || fill < 0.15 || fill > 0.9) continue;
    out->push_back(r);
  }
}

void FindTextLines(const std::vector<cv::Rect>& all_chars, const cv::Mat& gray, const DoorSignReaderOptions& o,
                   std::vector<Candidate>* out) {
  const int min_h = std::max(8, o.min_plate_height_px / 2);
  std::vector<cv::Rect> chars;
  for (const cv::Rect& r : all_chars) {
    if (r.height >= min_h) chars.push_back(r);
  }
  std::sort(chars.begin(), chars.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.x < b.x; });
  std::vector<int> next(chars.size(), -1);
  std::vector<bool> has_prev(chars.size(), false);
  for (size_t i = 0; i < chars.size(); ++i) {
    const cv::Rect& a = chars[i];
    for (size_t j = i + 1; j < chars.size(); ++j) {
      const cv::Rect& b = chars[j];
      if (b.x > a.br().x + a.height) break;
      const double ratio = static_cast<double>(b.height) / a.height;
      const double dy = std::abs((b.y + 0.5 * b.height) - (a.y + 0.5 * a.height));
      if (has_prev[j] || ratio < 0.75 || ratio > 1.33 || dy > 0.25 * a.height || b.x < a.br().x - 0.15 * a.height) {
        continue;
      }
      next[i] = static_cast<int>(j);
      has_prev[j] = true;
      break;
    }
  }
  // A line's outline runs from its first character's left edge to its last's right edge, each with
  // a margin of its own height: a line seen obliquely (characters shrinking, the baseline sloping) is
  // rectified with it.
  const cv::Rect2f image(0, 0, static_cast<float>(gray.cols - 1), static_cast<float>(gray.rows - 1));
  const auto clip = [&](cv::Point2f p) {
    return cv::Point2f(std::clamp(p.x, image.x, image.width), std::clamp(p.y, image.y, image.height));
  };
  for (size_t i = 0; i < chars.size(); ++i) {
    if (has_prev[i]) continue;
    const cv::Rect& first = chars[i];
    cv::Rect last = first, line = first;
    int count = 1;
    for (int j = next[i]; j >= 0; j = next[j], ++count) {
      last = chars[j];
      line |= last;
    }
    if (count < 2) continue;
    const float a = static_cast<float>(first.height), b = static_cast<float>(last.height);
    const std::array<cv::Point2f, 4> quad = {
        clip({first.x - a / 2, first.y - a / 3}), clip({last.br().x + b / 2, last.y - b / 3}),
        clip({last.br().x + b / 2, last.br().y + b / 3}), clip({first.x - a / 2, first.br().y + a / 3})};
    const cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>(quad.begin(), quad.end())) &
                         cv::Rect(0, 0, gray.cols, gray.rows);
    const double aspect = static_cast<double>(box.width) / box.height;
    if (aspect > o.max_image_aspect) continue;
    out->push_back({quad, box, static_cast<double>(box.area()), true});
  }
}

// What is left of a plate's ring or inset line at the crop's edges (dark strokes along an edge, or
// spanning the crop from one edge to the opposite one) is made white: tesseract reads it as a "1" or
// an "I", or loses its confidence over it. Characters keep a margin from the crop's edges.
void EraseEdgeLines(cv::Mat& inner) {
  cv::Mat dark, labels, stats, centroids;
  cv::threshold(inner, dark, 128, 255, cv::THRESH_BINARY_INV);
  const int n = cv::connectedComponentsWithStats(dark, labels, stats, centroids, 8, CV_32S);
  const int W = inner.cols, H = inner.rows;
  std::vector<uchar> erase(n, 0);
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool left = x == 0, right = x + w == W, top = y == 0, bottom = y + h == H;
    const bool edge = left || right || top || bottom;
    const bool spans = (top && bottom) || (left && right);
    const bool rule = (w > W / 2 && h < 0.15 * H) || (h > 0.8 * H && w < 0.15 * H);
    erase[i] = spans || (edge && rule);
  }
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* p = inner.ptr<uchar>(y);
    for (int x = 0; x < W; ++x) {
      if (erase[l[x]]) p[x] = 255;
    }
  }
}

// What signs say: room numbers ("605", "B12", "4172A"), words in capitals ("EXIT", "WC") or a
// capitalised word of four letters or more ("Office"). Wall texture, a shadow or a door handle that
// passes as a plate reads as one or two letters, or mixed-case fragments ("bE", "Aly").
bool SignLike(const std::string& text) {
  if (text.size() < 2) return false;
  const auto all = [&](size_t from, auto pred) {
    return std::all_of(text.begin() + from, text.end(), [&](char c) { return pred(static_cast<unsigned char>(c)); });
  };
  if (std::any_of(text.begin(), text.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    return true;
  }
  if (all(0, [](int c) { return std::isupper(c); })) return true;
  return text.size() >= 4 && std::isupper(static_cast<unsigned char>(text[0])) && all(1, [](int c) { return std::islower(c); });
}

}  // namespace

std::vector<SignReading> DoorSignReader::Read(const cv::Mat& rgb, std::vector<SignReading>* rejected) {
  WF_DEMAND(rgb.type() == CV_8UC3 && !rgb.empty());
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  // A photo is searched at a head camera's scale (the masks' windows are sized for it) and read at
  // its own.
  const int side = std::max(gray.cols, gray.rows);
  const double scale = side > options_.find_max_side_px ? static_cast<double>(options_.find_max_side_px) / side : 1.0;
  cv::Mat work = gray;
  if (scale < 1.0) cv::resize(gray, work, {}, scale, scale, cv::INTER_AREA);
  // Light plates as they are, dark plates (light text on navy, black, brown) in the negative.
  std::vector<Candidate> candidates;
  FindLightPlates(work, options_, &candidates);
  cv::Mat negative = 255 - work;
  FindLightPlates(negative, options_, &candidates);
  // Characters in both polarities: plates with characters inside are read first (a door, a window or
  // a panel is a four-cornered region too, and larger), then by area.
  std::vector<cv::Rect> dark_chars, light_chars;
  FindCharacters(work, &dark_chars);
  FindCharacters(negative, &light_chars);
  const auto holds_text = [&](const Candidate& c) {
    for (const auto* chars : {&dark_chars, &light_chars}) {
      for (const cv::Rect& r : *chars) {
        const cv::Point centre(r.x + r.width / 2, r.y + r.height / 2);
        if (c.box.contains(centre) && r.height >= 0.2 * c.box.height && r.height <= 0.9 * c.box.height) return true;
      }
    }
    return false;
  };
  std::vector<std::pair<bool, Candidate>> ranked;
  for (const Candidate& c : candidates) ranked.emplace_back(holds_text(c), c);
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first : a.second.area > b.second.area;
  });
  std::vector<Candidate> plates;
  for (const auto& [text, c] : ranked) plates.push_back(c);
  // Lines of text (once each, whichever polarity found them), largest first.
  std::vector<Candidate> found_lines, lines;
  if (options_.max_text_lines > 0) {
    FindTextLines(dark_chars, work, options_, &found_lines);
    FindTextLines(light_chars, negative, options_, &found_lines);
  }
  std::sort(found_lines.begin(), found_lines.end(),
            [](const Candidate& a, const Candidate& b) { return a.area > b.area; });
  for (const Candidate& c : found_lines) {
    const bool again = std::any_of(lines.begin(), lines.end(), [&](const Candidate& l) {
      return (l.box & c.box).area() > 0.5 * c.box.area();
    });
    if (!again) lines.push_back(c);
  }

  const auto read = [&](Candidate c) {
    for (cv::Point2f& p : c.corners) p *= 1.0 / scale;
    const cv::Rect box(cv::Point(static_cast<int>(c.box.x / scale), static_cast<int>(c.box.y / scale)),
                       cv::Point(static_cast<int>(std::lround(c.box.br().x / scale)),
                                 static_cast<int>(std::lround(c.box.br().y / scale))));
    const auto& q = c.corners;
    const double h = 0.5 * (Dist(q[0], q[3]) + Dist(q[1], q[2]));
    const double w = 0.5 * (Dist(q[0], q[1]) + Dist(q[3], q[2]));
    // A quad whose corners fell together (a line of one pixel, w / h not a number) holds nothing to
    // read; a rectified plate of no width was an OpenCV assertion that ended a suite's run.
    if (!(h >= 1.0 && w >= 1.0)) return SignReading{"", 0.0f, box, h, c.text_only};
    // An oblique plate is narrower than it is: stretch it back to at least the plates' aspect.
    const int H = options_.read_height_px;
    const int W = static_cast<int>(std::lround(H * std::max(w / h, options_.min_plate_aspect)));
    const std::array<cv::Point2f, 4> dst = {cv::Point2f(0, 0), cv::Point2f(W - 1.f, 0), cv::Point2f(W - 1.f, H - 1.f),
                                            cv::Point2f(0, H - 1.f)};
    cv::Mat plate;
    cv::warpPerspective(gray, plate, cv::getPerspectiveTransform(q.data(), dst.data()), {W, H},
                        scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    // Crop what is left of the border, stretch the contrast, and give tesseract a light margin.
    const int mx = std::max(2, W / 16), my = std::max(2, H / 12);
    cv::Mat inner = plate(cv::Rect(mx, my, W - 2 * mx, H - 2 * my)).clone();
    cv::normalize(inner, inner, 0, 255, cv::NORM_MINMAX);
    // Text is the minority of a plate's pixels: when the light ones are fewer, the text is light.
    cv::Mat light;
    cv::threshold(inner, light, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    const bool light_text = 2 * cv::countNonZero(light) < static_cast<int>(light.total());
    if (light_text) inner = 255 - inner;
    // Glare and uneven light: each pixel stretched between the darkest and lightest within half a
    // plate height (a character's strokes and the plate around them); where that span is small there
    // is no text, and the plate is made white.
    // Strokes are thin, a glare spot on a dark plate (dark once the plate is turned) is wide: only
    // what a closing narrower than a glare spot fills (the black top-hat) is kept. (On light plates,
    // where glare only fades the text, the top-hat loses more than it gains: two-line plates.)
    if (light_text) {
      cv::Mat closed_plate, hat;
      cv::morphologyEx(inner, closed_plate, cv::MORPH_CLOSE,
                       cv::getStructuringElement(cv::MORPH_ELLIPSE, {H / 5 | 1, H / 5 | 1}));
      cv::subtract(closed_plate, inner, hat);
      inner = 255 - hat;
    }
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {H / 2 | 1, H / 2 | 1});
    cv::Mat lo, hi;
    cv::erode(inner, lo, k);
    cv::dilate(inner, hi, k);
    cv::blur(lo, lo, {H / 4 | 1, H / 4 | 1});
    cv::blur(hi, hi, {H / 4 | 1, H / 4 | 1});
    cv::Mat f, lo_f, span;
    inner.convertTo(f, CV_32F);
    lo.convertTo(lo_f, CV_32F);
    hi.convertTo(span, CV_32F);
    span -= lo_f;
    cv::Mat flat = (f - lo_f) / cv::max(span, 1.0f) * 255.0f;
    flat.setTo(255.0f, span < kMinTextContrast);
    flat.convertTo(inner, CV_8U);
    EraseEdgeLines(inner);
    cv::copyMakeBorder(inner, inner, H / 4, H / 4, H / 4, H / 4, cv::BORDER_CONSTANT, cv::Scalar(255));
    const OcrResult r = text_->ReadLine(inner);
    return SignReading{r.text, r.confidence, box, h, c.text_only};
  };
  const auto accepted = [&](const SignReading& r) {
    if (r.confidence >= options_.min_confidence && SignLike(r.text)) return true;
    if (rejected) rejected->push_back(r);
    return false;
  };

  // A plate cut by the image's edge reads as part of its text ("60" of "605"): not read at all.
  const cv::Rect inside_edge(1, 1, work.cols - 2, work.rows - 2);
  const auto cut = [&](const Candidate& c) { return (c.box & inside_edge) != c.box; };
  std::vector<SignReading> out;
  std::vector<cv::Rect> read_plates;  // working-image boxes of the plates read
  // Up to max_plates plates are read. A hole inside a plate read (the inside of a "0", a "6") is not
  // a plate of its own, nor is another pass's copy of it; a plate that did not read is tried again in
  // one other outline (its ring's inside rather than its outside), no more.
  int tried = 0;
  std::vector<std::pair<cv::Rect, int>> failed;  // plates that did not read, and the outlines tried
  for (const Candidate& c : plates) {
    if (tried == options_.max_plates) break;
    const bool nested = std::any_of(read_plates.begin(), read_plates.end(),
                                    [&](const cv::Rect& p) { return (p & c.box).area() > 0.8 * c.box.area(); });
    if (cut(c) || nested) continue;
    auto same = std::find_if(failed.begin(), failed.end(), [&](const auto& f) {
      const double shared = (f.first & c.box).area();
      return shared > 0.8 * c.box.area() && shared > 0.5 * f.first.area();
    });
    if (same != failed.end() && same->second >= 2) continue;
    ++tried;
    const SignReading r = read(c);
    if (!accepted(r)) {
      if (same != failed.end()) {
        ++same->second;
      } else {
        failed.emplace_back(c.box, 1);
      }
      continue;
    }
    out.push_back(r);
    read_plates.push_back(c.box);
  }
  // Lines outside every plate read (a plate of two lines, or one whose outline was not found, reads
  // line by line), up to max_text_lines.
  int kept = 0;
  for (const Candidate& c : lines) {
    if (kept == options_.max_text_lines) break;
    const bool inside = std::any_of(read_plates.begin(), read_plates.end(), [&](const cv::Rect& p) {
      return (p & c.box).area() > 0.5 * c.box.area() || (p & c.box).area() > 0.5 * p.area();
    });
    if (inside || cut(c)) continue;
    ++kept;
    const SignReading r = read(c);
    if (accepted(r)) out.push_back(r);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const SignReading& a, const SignReading& b) { return a.box_px.area() > b.box_px.area(); });
  return out;
}

const char* SignOutcomeName(SignOutcome o) {
  switch (o) {
    case SignOutcome::kSignMatches: return "door_sign_matches";
    case SignOutcome::kSignMismatch: return "door_sign_mismatch";
    case SignOutcome::kSignUnreadable: return "door_sign_unreadable";
  }
  return "?";
}

SignEvent AnnounceSign(SignOutcome outcome, const std::string& expected, const std::string& read) {
  SignEvent e{outcome, expected, read, ""};
  switch (outcome) {
    case SignOutcome::kSignMatches: e.message = "Door sign reads " + read; break;
    case SignOutcome::kSignMismatch: e.message = "The sign here reads " + read + ", not " + expected; break;
    case SignOutcome::kSignUnreadable: e.message = "I could not read the door sign"; break;
  }
  return e;
}

void DoorSignCheckOptions::Validate() const {
  RequireRange(ask_within_m, 1e-6, 10.0, "door_sign.ask_within_m");
  RequireRange(sign_offset_m, 0.0, 3.0, "door_sign.sign_offset_m");
  RequireRange(max_bearing_deg, 1e-6, 180.0, "door_sign.max_bearing_deg");
  RequireRange(max_frames_per_door, 1, 100, "door_sign.max_frames_per_door");
  RequireRange(min_interval_s, 0.0, 10.0, "door_sign.min_interval_s");
  RequireRange(min_move_m, 0.0, 5.0, "door_sign.min_move_m");
  RequireRange(min_turn_deg, 0.0, 180.0, "door_sign.min_turn_deg");
  RequireRange(plate_height_m, 1e-6, 2.0, "door_sign.plate_height_m");
  RequireRange(max_sign_from_door_m, 1e-6, 10.0, "door_sign.max_sign_from_door_m");
  RequireRange(min_mismatch_reads, 1, 100, "door_sign.min_mismatch_reads");
  RequireRange(head_camera_height_m, 0.0, 3.0, "door_sign.head_camera_height_m");
  RequireRange(sign_height_m, 0.0, 3.0, "door_sign.sign_height_m");
  RequireRange(max_height_error_m, 0.0, 3.0, "door_sign.max_height_error_m");
  reader.Validate();
}

std::string DoorGoalRoom(const std::string& what) {
  for (const std::string prefix : {"in front of the door of ", "door of "}) {
    if (what.rfind(prefix, 0) == 0 && what.size() > prefix.size()) return what.substr(prefix.size());
  }
  return "";
}

DoorSignCheck::DoorSignCheck(const DoorSignCheckOptions& options) : options_(options) { options_.Validate(); }

std::optional<SignEvent> DoorSignCheck::Settle(Door& door) {
  door.done = true;
  if (door.frames == 0) return std::nullopt;  // never looked: nothing to say
  ++doors_checked_;
  // The text read most often; a single misreading is not enough to warn the walker.
  std::map<std::string, int> counts;
  for (const std::string& t : door.other_texts) ++counts[t];
  const auto best = std::max_element(counts.begin(), counts.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  if (best != counts.end() && best->second >= options_.min_mismatch_reads) {
    return AnnounceSign(SignOutcome::kSignMismatch, door.room, best->first);
  }
  return AnnounceSign(SignOutcome::kSignUnreadable, door.room, "");
}

SignCheckStep DoorSignCheck::Update(const PoseEstimate& pose, const std::vector<GuidanceGoal>& goals, int goal_index,
                                    std::chrono::nanoseconds now) {
  SignCheckStep step;
  const bool valid_goal = goal_index >= 0 && goal_index < static_cast<int>(goals.size());
  const std::string room = valid_goal ? DoorGoalRoom(goals[goal_index].what) : "";
  // The door's own place: for the approach goal in front of it, the door goal after it.
  // The door's own place: for the approach goal in front of it, the door goal after it; the wall's
  // normal runs from the approach goal to the door.
  Eigen::Vector2d door_m = valid_goal ? goals[goal_index].position_m : Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> into_m;
  const auto normal = [&](const GuidanceGoal& approach, const GuidanceGoal& door) {
    const Eigen::Vector2d d = door.position_m - approach.position_m;
    if (d.norm() > 0.2) into_m = d.normalized();
  };
  if (!room.empty()) {
    const int n = static_cast<int>(goals.size());
    if (goals[goal_index].what.rfind("in front of", 0) == 0 && goal_index + 1 < n &&
        goals[goal_index + 1].what == "door of " + room) {
      door_m = goals[goal_index + 1].position_m;
      normal(goals[goal_index], goals[goal_index + 1]);
    } else if (goal_index > 0 && goals[goal_index - 1].what == "in front of the door of " + room) {
      normal(goals[goal_index - 1], goals[goal_index]);
    }
  }
  int index = -1;
  if (!room.empty()) {
    for (size_t i = 0; i < doors_.size(); ++i) {
      if (doors_[i].room == room && (doors_[i].position_m - door_m).norm() < 1.0) index = static_cast<int>(i);
    }
    if (index < 0) {
      doors_.push_back({room, door_m, into_m, 0, {}, false});
      index = static_cast<int>(doors_.size()) - 1;
    }
  }
  // The route moved on from a door without a verdict: settle it now.
  if (current_ >= 0 && current_ != index && !doors_[current_].done) step.event = Settle(doors_[current_]);
  current_ = index;
  if (index < 0 || !pose.valid) return step;
  Door& door = doors_[index];
  if (door.done || door.frames >= options_.max_frames_per_door) return step;
  if (!door.into_m && into_m) door.into_m = into_m;
  const auto in_view = [&](const Eigen::Vector2d& place_m) {
    const Eigen::Vector2d v = place_m - pose.position_m;
    if (v.norm() > options_.ask_within_m) return false;
    const double bearing = belt_model::WrapAngle(std::atan2(v.y(), v.x()) - pose.heading_rad);
    return std::abs(bearing) <= options_.max_bearing_deg * kDeg;
  };
  bool ask = false;
  if (door.into_m) {
    const Eigen::Vector2d along(-door.into_m->y(), door.into_m->x());
    ask = in_view(door.position_m + options_.sign_offset_m * along) ||
          in_view(door.position_m - options_.sign_offset_m * along);
  } else {
    ask = in_view(door.position_m);
  }
  if (!ask) return step;
  if (last_ask_) {
    if (std::chrono::duration<double>(now - *last_ask_).count() < options_.min_interval_s) return step;
    const double moved_m = (pose.position_m - last_ask_pose_.position_m).norm();
    const double turned = std::abs(belt_model::WrapAngle(pose.heading_rad - last_ask_pose_.heading_rad));
    if (moved_m < options_.min_move_m && turned < options_.min_turn_deg * kDeg) return step;
  }
  last_ask_ = now;
  last_ask_pose_ = pose;
  step.wants_frame = true;
  return step;
}

std::optional<SignEvent> DoorSignCheck::Consume(const cv::Mat& rgb, const sensors::CameraIntrinsics& k,
                                                const PoseEstimate& pose, std::chrono::nanoseconds now) {
  WF_DEMAND(rgb.cols == k.width && rgb.rows == k.height && k.fx > 0 && k.fy > 0);
  if (current_ < 0 || doors_[current_].done) return std::nullopt;
  if (!reader_) {
    // Lines of text with no plate around them have no plate height to range them by, and are
    // dropped below: the check's reader does not spend OCR on them.
    DoorSignReaderOptions reader = options_.reader;
    reader.max_text_lines = 0;
    reader_ = std::make_unique<DoorSignReader>(reader);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SignReading> readings = reader_->Read(rgb);
  read_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return Consume(readings, k, pose, now);
}

std::optional<SignEvent> DoorSignCheck::Consume(const std::vector<SignReading>& readings,
                                                const sensors::CameraIntrinsics& k, const PoseEstimate& pose,
                                                std::chrono::nanoseconds) {
  WF_DEMAND(k.fx > 0 && k.fy > 0);
  if (current_ < 0 || doors_[current_].done) return std::nullopt;
  Door& door = doors_[current_];
  ++frames_;
  ++door.frames;
  // Where each plate is: range from its known height, bearing from its centre column.
  SignLandmarkOptions ranging;
  ranging.plate_height_m = options_.plate_height_m;
  ranging.camera_height_m = options_.head_camera_height_m;
  bool matched = false;
  std::string matched_text;
  last_plates_.clear();
  for (const SignReading& r : readings) {
    const std::optional<SignSighting> s = SightSign(r, k, ranging);
    if (!s) continue;  // no plate outline: no plate height to range it by
    const double a = pose.heading_rad + s->bearing_rad;
    const Eigen::Vector2d at_m = pose.position_m + s->range_m * Eigen::Vector2d(std::cos(a), std::sin(a));
    last_plates_.push_back({r, (at_m - door.position_m).norm(), s->height_m});
    if (last_plates_.back().from_door_m > options_.max_sign_from_door_m ||
        std::abs(s->height_m - options_.sign_height_m) > options_.max_height_error_m) {
      continue;
    }
    ++signs_read_;
    if (wf::SameTextIgnoringCase(r.text, door.room)) {
      matched = true;
      matched_text = r.text;
    } else {
      door.other_texts.push_back(r.text);
    }
  }
  if (matched) {
    door.done = true;
    ++doors_checked_;
    ++doors_matched_;
    return AnnounceSign(SignOutcome::kSignMatches, door.room, matched_text);
  }
  if (door.frames >= options_.max_frames_per_door) return Settle(door);
  return std::nullopt;
}

}  // namespace navstack
