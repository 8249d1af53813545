#include "navstack/plan_skeleton.h"

#include <cmath>
#include <limits>
#include <map>

#include "common/error.h"

namespace navstack {
namespace {

constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};  // P2..P9 clockwise from north
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

// Ramer-Douglas-Peucker on a pixel path; returns the kept indices (first and last included).
void Simplify(const std::vector<cv::Point>& p, int i0, int i1, double tol, std::vector<int>* keep) {
  double best = -1.0;
  int arg = -1;
  const cv::Point2d a = p[i0], b = p[i1];
  const cv::Point2d ab = b - a;
  const double len = std::hypot(ab.x, ab.y);
  for (int i = i0 + 1; i < i1; ++i) {
    const cv::Point2d ap = cv::Point2d(p[i]) - a;
    const double d = len > 1e-9 ? std::abs(ab.x * ap.y - ab.y * ap.x) / len : std::hypot(ap.x, ap.y);
    if (d > best) best = d, arg = i;
  }
  if (arg >= 0 && best > tol) {
    Simplify(p, i0, arg, tol, keep);
    keep->push_back(arg);
    Simplify(p, arg, i1, tol, keep);
  }
}

}  // namespace

/* Zhang & Suen (1984), two sub-iterations per pass until nothing changes. */
cv::Mat ThinZhangSuen(const cv::Mat& mask) {
  WF_DEMAND(mask.type() == CV_8UC1);
  cv::Mat img(mask.rows + 2, mask.cols + 2, CV_8UC1, cv::Scalar(0));
  cv::Mat inner = img(cv::Rect(1, 1, mask.cols, mask.rows));
  cv::Mat fg = mask != 0;
  fg.convertTo(inner, CV_8UC1, 1.0 / 255.0);
  std::vector<cv::Point> remove;
  for (bool changed = true; changed;) {
    changed = false;
    for (int sub = 0; sub < 2; ++sub) {
      remove.clear();
      for (int y = 1; y < img.rows - 1; ++y) {
        const uchar* up = img.ptr<uchar>(y - 1);
        const uchar* row = img.ptr<uchar>(y);
        const uchar* dn = img.ptr<uchar>(y + 1);
        for (int x = 1; x < img.cols - 1; ++x) {
          if (!row[x]) continue;
          const int p[8] = {up[x], up[x + 1], row[x + 1], dn[x + 1], dn[x], dn[x - 1], row[x - 1], up[x - 1]};
          const int b = p[0] + p[1] + p[2] + p[3] + p[4] + p[5] + p[6] + p[7];
          if (b < 2 || b > 6) continue;
          int a = 0;
          for (int k = 0; k < 8; ++k) a += (!p[k] && p[(k + 1) % 8]);
          if (a != 1) continue;
          if (sub == 0 ? (p[0] * p[2] * p[4] || p[2] * p[4] * p[6])
                       : (p[0] * p[2] * p[6] || p[0] * p[4] * p[6])) {
            continue;
          }
          remove.push_back({x, y});
        }
      }
      for (const cv::Point& q : remove) img.at<uchar>(q) = 0;
      changed = changed || !remove.empty();
    }
  }
  return img(cv::Rect(1, 1, mask.cols, mask.rows)).clone();
}

/* Pixels are classified by their crossing number (1 end, 2 line, >= 3 junction); keys become nodes
 * too. Every chain of line pixels between two nodes is traced once and simplified into corners. */
SkeletonGraph SkeletonToGraph(const cv::Mat& skel, const std::vector<cv::Point2d>& keys,
                              double corner_tolerance_px, double min_spur_px, std::vector<int>* snapped) {
  WF_DEMAND(skel.type() == CV_8UC1);
  SkeletonGraph g;
  std::vector<cv::Point> pix;
  for (int y = 0; y < skel.rows; ++y) {
    for (int x = 0; x < skel.cols; ++x) {
      if (skel.at<uchar>(y, x)) pix.push_back({x, y});
    }
  }
  snapped->assign(keys.size(), -1);
  if (pix.empty()) return g;
  auto on = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < skel.cols && y < skel.rows && skel.at<uchar>(y, x) != 0;
  };
  cv::Mat node_at(skel.size(), CV_32S, cv::Scalar(-1));
  auto add_node = [&](cv::Point p) {
    int& id = node_at.at<int>(p);
    if (id < 0) {
      id = static_cast<int>(g.nodes.size());
      g.nodes.push_back(cv::Point2d(p));
      g.key_of_node.push_back(-1);
    }
    return id;
  };
  for (const cv::Point& p : pix) {
    int n[8], crossings = 0, count = 0;
    for (int k = 0; k < 8; ++k) n[k] = on(p.x + kDx[k], p.y + kDy[k]), count += n[k];
    for (int k = 0; k < 8; ++k) crossings += (!n[k] && n[(k + 1) % 8]);
    if (count <= 1 || crossings != 2) add_node(p);
  }
  std::vector<cv::Point> key_pix(keys.size());
  for (size_t k = 0; k < keys.size(); ++k) {
    double best = std::numeric_limits<double>::infinity();
    for (const cv::Point& p : pix) {
      const double d = std::hypot(p.x - keys[k].x, p.y - keys[k].y);
      if (d < best) best = d, key_pix[k] = p;
    }
    const int id = add_node(key_pix[k]);
    (*snapped)[k] = id;
    if (g.key_of_node[id] < 0) g.key_of_node[id] = static_cast<int>(k);
  }
  cv::Mat visited(skel.size(), CV_8UC1, cv::Scalar(0));
  std::map<std::pair<int, int>, bool> direct;
  const size_t base_nodes = g.nodes.size();
  for (size_t s = 0; s < base_nodes; ++s) {
    const cv::Point start(static_cast<int>(g.nodes[s].x), static_cast<int>(g.nodes[s].y));
    for (int k0 = 0; k0 < 8; ++k0) {
      cv::Point q(start.x + kDx[k0], start.y + kDy[k0]);
      if (!on(q.x, q.y)) continue;
      std::vector<cv::Point> path = {start, q};
      int end = node_at.at<int>(q);
      if (end >= 0) {
        const auto key = std::minmax(static_cast<int>(s), end);
        if (end == static_cast<int>(s) || direct[key]) continue;
        direct[key] = true;
      } else {
        if (visited.at<uchar>(q)) continue;
        visited.at<uchar>(q) = 1;
        cv::Point prev = start, cur = q;
        while (end < 0) {
          cv::Point next(-1, -1);
          // A node next to the chain ends it; otherwise prefer 4-neighbours.
          for (int k = 0; k < 8 && end < 0; ++k) {
            const cv::Point c(cur.x + kDx[k], cur.y + kDy[k]);
            if (c == prev || !on(c.x, c.y)) continue;
            const int id = node_at.at<int>(c);
            if (id >= 0 && !(id == static_cast<int>(s) && path.size() < 3)) end = id, next = c;
          }
          if (end >= 0) break;
          for (int pass = 0; pass < 2 && next.x < 0; ++pass) {
            for (int k = pass; k < 8; k += 2) {
              const cv::Point c(cur.x + kDx[k], cur.y + kDy[k]);
              if (on(c.x, c.y) && !visited.at<uchar>(c) && node_at.at<int>(c) < 0) {
                next = c;
                break;
              }
            }
          }
          if (next.x < 0) {  // dead end (a pixel the classifier missed): make it a node
            end = add_node(cur);
            break;
          }
          visited.at<uchar>(next) = 1;
          prev = cur;
          cur = next;
          path.push_back(cur);
        }
        if (path.back() != cv::Point(static_cast<int>(g.nodes[end].x), static_cast<int>(g.nodes[end].y))) {
          path.push_back(cv::Point(static_cast<int>(g.nodes[end].x), static_cast<int>(g.nodes[end].y)));
        }
      }
      std::vector<double> along(path.size(), 0.0);
      for (size_t i = 1; i < path.size(); ++i) {
        along[i] = along[i - 1] + std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
      }
      std::vector<int> keep = {0};
      Simplify(path, 0, static_cast<int>(path.size()) - 1, corner_tolerance_px, &keep);
      keep.push_back(static_cast<int>(path.size()) - 1);
      int a = static_cast<int>(s);
      for (size_t i = 1; i < keep.size(); ++i) {
        const int b = i + 1 == keep.size() ? end : add_node(path[keep[i]]);
        if (a != b) g.edges.push_back({a, b, along[keep[i]] - along[keep[i - 1]]});
        a = b;
      }
    }
  }
  // Drop short spurs ending at a non-key end point (thinning noise at corridor corners and ends).
  for (int round = 0; round < 2; ++round) {
    std::vector<int> degree(g.nodes.size(), 0);
    for (const auto& e : g.edges) ++degree[e.a], ++degree[e.b];
    std::vector<SkeletonGraph::Edge> kept;
    for (const auto& e : g.edges) {
      const bool spur = e.length < min_spur_px &&
                        ((degree[e.a] == 1 && g.key_of_node[e.a] < 0 && degree[e.b] > 2) ||
                         (degree[e.b] == 1 && g.key_of_node[e.b] < 0 && degree[e.a] > 2));
      if (!spur) kept.push_back(e);
    }
    g.edges.swap(kept);
  }
  return g;
}

}  // namespace navstack
