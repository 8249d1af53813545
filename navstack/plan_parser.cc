#include "navstack/plan_parser.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numeric>
#include <regex>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "navstack/plan_skeleton.h"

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

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// Links each box to its nearest follower along the reading direction (x, or y when `vertical`),
// then keeps chains of 3 or more: the triplet rule, for runs of any length.
std::vector<Group> GroupCharacters(std::vector<Box>& boxes, bool vertical, int min_count) {
  auto along = [&](const cv::Rect& r) { return vertical ? r.y : r.x; };
  auto len = [&](const cv::Rect& r) { return vertical ? r.height : r.width; };
  auto across = [&](const cv::Rect& r) { return vertical ? r.x : r.y; };
  auto size = [&](const cv::Rect& r) { return vertical ? r.width : r.height; };  // character height
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
    if (!boxes[i].used && len(boxes[i].r) <= 1.4 * size(boxes[i].r)) order.push_back(i);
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
    if (static_cast<int>(members.size()) < min_count || members.size() > 14) continue;
    Group g;
    g.vertical = vertical;
    g.count = static_cast<int>(members.size());
    g.r = boxes[members[0]].r;
    std::vector<int> sizes;
    for (int m : members) g.r |= boxes[m].r, sizes.push_back(size(boxes[m].r)), boxes[m].used = true;
    std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
    g.char_px = sizes[sizes.size() / 2];
    groups.push_back(g);
  }
  return groups;
}

cv::Mat PrepareCrop(const cv::Mat& gray, const Group& g, int rotate_code, bool thicken) {
  const int pad = static_cast<int>(std::ceil(0.3 * g.char_px)) + 2;
  const cv::Rect roi = (g.r + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & cv::Rect(0, 0, gray.cols, gray.rows);
  cv::Mat crop = gray(roi).clone();
  const double s = std::clamp(40.0 / g.char_px, 0.5, 4.0);
  if (std::abs(s - 1.0) > 0.05) cv::resize(crop, crop, {}, s, s, s > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
  cv::threshold(crop, crop, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  // Plans print numbers in hairline fonts; tesseract reads strokes of a few pixels far better.
  const int stroke = static_cast<int>(std::round(s * g.char_px / 14.0));
  if (thicken && stroke >= 2) cv::erode(crop, crop, cv::getStructuringElement(cv::MORPH_ELLIPSE, {stroke, stroke}));
  cv::copyMakeBorder(crop, crop, 16, 16, 16, 16, cv::BORDER_CONSTANT, cv::Scalar(255));
  if (rotate_code >= 0) cv::rotate(crop, crop, rotate_code);
  return crop;
}

Eigen::Vector2d ToE(const cv::Point2d& p) { return {p.x, p.y}; }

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
  if (min_char_px < 4 || min_char_px > max_char_px) {
    throw wf::InputError("plan.min_char_px = " + std::to_string(min_char_px) + ": must be in [4, max_char_px]");
  }
  if (max_char_px > 1000) throw wf::InputError("plan.max_char_px = " + std::to_string(max_char_px) + ": must be <= 1000");
  if (!(max_deskew_deg >= 0.0 && max_deskew_deg <= 30.0)) {
    throw wf::InputError("plan.max_deskew_deg = " + std::to_string(max_deskew_deg) + ": must be in [0, 30]");
  }
  ocr.Validate();
}

PlanParser::PlanParser(const PlanParseOptions& options) : options_(options) {
  options_.Validate();
  reader_ = std::make_unique<TextReader>(options_.ocr);
}

PlanParser::~PlanParser() = default;

PlanParse PlanParser::Parse(const cv::Mat& image) {
  if (image.empty()) throw wf::InputError("plan image is empty (0 pixels)");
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
  cv::Mat M = cv::Mat::eye(2, 3, CV_64F), Minv = cv::Mat::eye(2, 3, CV_64F);
  if (options_.max_deskew_deg > 0) {
    cv::Mat small;
    const double f = std::min(1.0, 800.0 / std::max(gray0.cols, gray0.rows));
    cv::resize(gray0, small, {}, f, f, cv::INTER_AREA);
    out.deskew_deg = EstimateSkewDeg(small, options_.max_deskew_deg);
    if (std::abs(out.deskew_deg) > 0.15) {
      const cv::Point2f c(gray0.cols / 2.0f, gray0.rows / 2.0f);
      M = cv::getRotationMatrix2D(c, out.deskew_deg, 1.0);
      cv::invertAffineTransform(M, Minv);
      cv::warpAffine(gray0, gray, M, gray0.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
    } else {
      out.deskew_deg = 0.0;
    }
  }
  auto to_input = [&](const cv::Point2d& p) {
    const double* m = Minv.ptr<double>(0);
    const double* n = Minv.ptr<double>(1);
    return cv::Point2d(m[0] * p.x + m[1] * p.y + m[2], n[0] * p.x + n[1] * p.y + n[2]);
  };
  cv::Mat ink;
  cv::adaptiveThreshold(gray, ink, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY_INV, 31, 25);
  lap(out.timings.preprocess);

  // --- edges: Canny, connected edge pixels, one box each ------------------------------------------
  cv::Mat edges, labels, stats, centroids;
  cv::Canny(gray, edges, 60, 160);
  const int ncomp = cv::connectedComponentsWithStats(edges, labels, stats, centroids, 8, CV_32S);
  std::vector<Box> boxes;
  for (int i = 1; i < ncomp; ++i) {
    const cv::Rect r(stats.at<int>(i, 0), stats.at<int>(i, 1), stats.at<int>(i, 2), stats.at<int>(i, 3));
    const int big = std::max(r.width, r.height);
    if (big >= options_.min_char_px && big <= options_.max_char_px) boxes.push_back({r});
  }
  lap(out.timings.edges);

  // --- grouping: drop boxes inside others (inner rings of 0, 8, a...), chain rows, then columns ---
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
            if (j != i && (a & boxes[j].r) == a && boxes[j].r.area() > a.area()) {
              inside = true;
              break;
            }
          }
        }
      }
      if (!inside) kept.push_back(boxes[i]);
    }
    boxes.swap(kept);
  }
  std::vector<Group> groups = GroupCharacters(boxes, false, 3);
  for (Group& g : GroupCharacters(boxes, true, 3)) groups.push_back(g);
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
    const std::vector<int> codes = g.vertical ? std::vector<int>{cv::ROTATE_90_CLOCKWISE, cv::ROTATE_90_COUNTERCLOCKWISE}
                                              : std::vector<int>{-1};
    for (int code : codes) {
      for (const bool thicken : {true, false}) {
        const cv::Mat crop = PrepareCrop(gray, g, code, thicken);
        const OcrResult r = reader_->ReadLine(crop);
        const std::string room = RoomLabel(r.text), lm = room.empty() ? LandmarkKind(r.text) : "";
        const bool valid = (!room.empty() || !lm.empty()) && r.confidence >= options_.min_ocr_confidence;
        const bool right_length = static_cast<int>(r.text.size()) == g.count;
        const int score = (valid ? 2 : 0) + (right_length ? 1 : 0);
        if (score > best_score || (score == best_score && r.confidence > best.confidence)) {
          best = r, best_room = room, best_landmark = lm, best_score = score;
        }
        if (best_score == 3) break;
      }
      if (best_score == 3) break;
    }
    Read rd{g, {}};
    rd.t.confidence = best.confidence;
    rd.t.vertical = g.vertical;
    rd.t.text = best_room.empty() ? best.text : best_room;
    rd.t.landmark = best_landmark;
    if (best.confidence >= options_.min_ocr_confidence) {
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
  cv::Mat free_labels, fstats, fcent;
  const int nfree = cv::connectedComponentsWithStats(walls == 0, free_labels, fstats, fcent, 4, CV_32S);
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
  std::vector<int> rooms_in(nfree, 0);
  std::vector<int> room_comp(reads.size(), -1);
  for (size_t i = 0; i < reads.size(); ++i) {
    if (reads[i].t.kind != TextRead::Kind::kRoom) continue;
    const int c = surrounding(reads[i].g);
    room_comp[i] = c;
    if (c > 0) ++rooms_in[c];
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
  for (size_t i = 0; i < reads.size(); ++i) {
    if (reads[i].t.kind != TextRead::Kind::kRoom) continue;
    SchemaRoom room;
    room.label = reads[i].t.text;
    room.label_px = reads[i].t.centre_px;
    const int c = room_comp[i];
    if (c > 0 && rooms_in[c] == 1) {
      cv::Rect B(fstats.at<int>(c, 0), fstats.at<int>(c, 1), fstats.at<int>(c, 2), fstats.at<int>(c, 3));
      B = B + cv::Point(1, 1) - cv::Size(2, 2);
      // Hallway pixels inside the room's rectangle: where a door's swing reaches into the room.
      cv::Mat sector(B.size(), CV_8UC1, cv::Scalar(0));
      for (int y = 0; y < B.height; ++y) {
        const int* fl = free_labels.ptr<int>(B.y + y) + B.x;
        uchar* s = sector.ptr<uchar>(y);
        for (int x = 0; x < B.width; ++x) {
          const int l = fl[x];
          s[x] = (l > 0 && l != c && rooms_in[l] == 0) ? 255 : 0;
        }
      }
      cv::Mat sl, ss, sc;
      const int ns = cv::connectedComponentsWithStats(sector, sl, ss, sc, 4, CV_32S);
      int best = -1;
      double best_area = 0;
      for (int k = 1; k < ns; ++k) {
        const int w = ss.at<int>(k, 2), h = ss.at<int>(k, 3), a = ss.at<int>(k, 4);
        const double aspect = static_cast<double>(w) / h;
        const double fill = static_cast<double>(a) / (w * h);
        const int x0 = ss.at<int>(k, 0), y0 = ss.at<int>(k, 1);
        const bool touches = x0 <= 2 || y0 <= 2 || x0 + w >= B.width - 2 || y0 + h >= B.height - 2;
        if (touches && std::max(w, h) >= 0.8 * char_px && std::max(w, h) <= 6 * char_px && aspect > 0.3 &&
            aspect < 3.3 && fill > 0.3 && fill < 0.97 && a > best_area) {
          best = k, best_area = a;
        }
      }
      if (best > 0) {
        // The wall side is the rectangle side the sector touches over the longest run.
        const int strip = 3;
        int counts[4] = {0, 0, 0, 0};  // left, right, top, bottom
        for (int y = 0; y < B.height; ++y) {
          for (int x = 0; x < B.width; ++x) {
            if (sl.at<int>(y, x) != best) continue;
            counts[0] += x < strip, counts[1] += x >= B.width - strip;
            counts[2] += y < strip, counts[3] += y >= B.height - strip;
          }
        }
        const int side = static_cast<int>(std::max_element(counts, counts + 4) - counts);
        const bool horizontal_wall = side >= 2;
        // Gap extent along the wall and the sector's depth into the room at each end.
        int lo = 1 << 30, hi = -1;
        std::vector<int> depth(horizontal_wall ? B.width : B.height, 0);
        for (int y = 0; y < B.height; ++y) {
          for (int x = 0; x < B.width; ++x) {
            if (sl.at<int>(y, x) != best) continue;
            const int pos = horizontal_wall ? x : y;
            const int d = side == 0 ? x : side == 1 ? B.width - 1 - x : side == 2 ? y : B.height - 1 - y;
            depth[pos] = std::max(depth[pos], d + 1);
            const bool at_wall = d < strip;
            if (at_wall) lo = std::min(lo, pos), hi = std::max(hi, pos);
          }
        }
        if (hi >= lo) {
          const double wall = side == 0 ? B.x - 1 : side == 1 ? B.x + B.width : side == 2 ? B.y - 1 : B.y + B.height;
          const double org = horizontal_wall ? B.x : B.y;
          const double mid = org + (lo + hi) / 2.0;
          const cv::Point2d door = horizontal_wall ? cv::Point2d(mid, wall) : cv::Point2d(wall, mid);
          const bool hinge_lo = depth[lo] + depth[std::min(lo + 2, hi)] >= depth[hi] + depth[std::max(hi - 2, lo)];
          const double ph = org + (hinge_lo ? lo : hi), pl = org + (hinge_lo ? hi : lo);
          const cv::Point2d hinge = horizontal_wall ? cv::Point2d(ph, wall) : cv::Point2d(wall, ph);
          const cv::Point2d latch = horizontal_wall ? cv::Point2d(pl, wall) : cv::Point2d(wall, pl);
          const cv::Point2d normal = side == 0 ? cv::Point2d(-1, 0) : side == 1 ? cv::Point2d(1, 0)
                                   : side == 2 ? cv::Point2d(0, -1) : cv::Point2d(0, 1);
          // The anchor: cross the wall into hallway space, then half a door width further.
          const double width = hi - lo + 1;
          cv::Point2d entry = door + normal * (0.75 * width);
          for (int s = 1; s < 4 * width; ++s) {
            const cv::Point q(cvRound(door.x + normal.x * s), cvRound(door.y + normal.y * s));
            if (!cv::Rect(0, 0, walls.cols, walls.rows).contains(q)) break;
            const int l = free_labels.at<int>(q);
            if (l > 0 && l != c && rooms_in[l] == 0) {
              entry = cv::Point2d(q) + normal * (0.5 * width);
              break;
            }
          }
          room.door_px = ToE(to_input(door));
          room.entry_px = ToE(to_input(entry));
          out.doors.push_back({room.label, *room.door_px, ToE(to_input(hinge)), ToE(to_input(latch)), *room.entry_px});
        }
      }
    }
    rooms.push_back(room);
    room_read.push_back(static_cast<int>(i));
  }
  lap(out.timings.doors);

  // --- graph: hallway skeleton with anchors and landmarks as nodes --------------------------------
  Schema::Parts parts;
  parts.image_width = image.cols;
  parts.image_height = image.rows;
  parts.scale_m_per_px = options_.scale_m_per_px;
  parts.rooms = rooms;
  for (const Read& rd : reads) {
    if (rd.t.kind == TextRead::Kind::kLandmark) parts.landmarks.push_back({rd.t.landmark, rd.t.text, rd.t.centre_px});
  }
  const double f = std::clamp(std::round(std::max(char_px, 12.0) / 6.0), 1.0, 8.0);
  // Hallway space: free components that hold an anchor (or a landmark word) and no room number.
  std::vector<char> hallway(nfree, 0);
  auto mark = [&](const cv::Point2d& p_in, double radius) {
    // p_in is in input pixels; go back to working pixels.
    const double* m = M.ptr<double>(0);
    const double* n = M.ptr<double>(1);
    const cv::Point2d p(m[0] * p_in.x + m[1] * p_in.y + m[2], n[0] * p_in.x + n[1] * p_in.y + n[2]);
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
  for (const SchemaLandmark& l : parts.landmarks) mark({l.px.x(), l.px.y()}, 1);
  cv::Mat hall(walls.size(), CV_8UC1);
  for (int y = 0; y < hall.rows; ++y) {
    const int* fl = free_labels.ptr<int>(y);
    uchar* h = hall.ptr<uchar>(y);
    for (int x = 0; x < hall.cols; ++x) h[x] = hallway[fl[x]] && fl[x] > 0 ? 255 : 0;
  }
  cv::Mat hall_small;
  cv::resize(hall, hall_small, {}, 1.0 / f, 1.0 / f, cv::INTER_AREA);
  hall_small = hall_small >= 128;
  {
    // Fill small holes (furniture, stray marks) so that the skeleton does not loop around them.
    cv::Mat hl, hs, hc;
    const int nh = cv::connectedComponentsWithStats(hall_small == 0, hl, hs, hc, 4, CV_32S);
    const double max_hole = std::pow(3.0 * std::max(char_px, 12.0) / f, 2);
    for (int k = 1; k < nh; ++k) {
      const bool border = hs.at<int>(k, 0) == 0 || hs.at<int>(k, 1) == 0 ||
                          hs.at<int>(k, 0) + hs.at<int>(k, 2) == hall_small.cols ||
                          hs.at<int>(k, 1) + hs.at<int>(k, 3) == hall_small.rows;
      if (!border && hs.at<int>(k, 4) < max_hole) hall_small.setTo(255, hl == k);
    }
  }
  const cv::Mat skel = ThinZhangSuen(hall_small);
  std::vector<cv::Point2d> keys;  // in skeleton pixels: entries first, then landmarks
  auto to_small = [&](const Eigen::Vector2d& p_in) {
    const double* m = M.ptr<double>(0);
    const double* n = M.ptr<double>(1);
    const double x = m[0] * p_in.x() + m[1] * p_in.y() + m[2], y = n[0] * p_in.x() + n[1] * p_in.y() + n[2];
    return cv::Point2d((x + 0.5) / f - 0.5, (y + 0.5) / f - 0.5);
  };
  std::vector<int> key_room, key_landmark;
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (rooms[i].entry_px) keys.push_back(to_small(*rooms[i].entry_px)), key_room.push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < parts.landmarks.size(); ++i) {
    keys.push_back(to_small(parts.landmarks[i].px)), key_landmark.push_back(static_cast<int>(i));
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
