// Rule-based feature detection on world-plane silhouettes (rows of runs, extremes, narrowest/widest rows).
#include "fitting/photo/plane_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "fitting/photo/raster.h"

namespace station::photo {
namespace {

struct Run {
  int a = 0, b = 0;  // inclusive columns
  int width() const { return b - a + 1; }
  double mid() const { return 0.5 * (a + b); }
};

using Rows = std::vector<std::vector<Run>>;

Rows runsOf(const PlaneMask& m) {
  Rows rows(m.rows);
  for (int r = 0; r < m.rows; ++r) {
    int c = 0;
    while (c < m.cols) {
      while (c < m.cols && !m.at(c, r))
        ++c;
      if (c >= m.cols) break;
      const int a = c;
      while (c < m.cols && m.at(c, r))
        ++c;
      rows[r].push_back({a, c - 1});
    }
  }
  return rows;
}

// The run containing column c, or the nearest one; nullptr when the row is empty.
const Run* runAt(const std::vector<Run>& row, double c) {
  const Run* best = nullptr;
  double bestD = std::numeric_limits<double>::infinity();
  for (const Run& r : row) {
    const double d = c < r.a ? r.a - c : (c > r.b ? c - r.b : 0.0);
    if (d < bestD) {
      bestD = d;
      best = &r;
    }
  }
  return best;
}

// The first run beyond `torso` on side s (+1 = increasing columns), or nullptr.
const Run* lateralRun(const std::vector<Run>& row, const Run& torso, int s) {
  const Run* best = nullptr;
  for (const Run& r : row) {
    if (s > 0 && r.a > torso.b && (!best || r.a < best->a)) best = &r;
    if (s < 0 && r.b < torso.a && (!best || r.b > best->b)) best = &r;
  }
  return best;
}

// The run on side s of column xc (s = +1: mid beyond xc) nearest to it, else the run nearest xc.
const Run* legRunOf(const std::vector<Run>& row, double xc, int s) {
  const Run* best = nullptr;
  for (const Run& run : row) {
    if ((run.mid() - xc) * s <= 0) continue;
    if (!best || std::abs(run.mid() - xc) < std::abs(best->mid() - xc)) best = &run;
  }
  return best ? best : runAt(row, xc);
}

// Least-squares line col = a + b row through (row, col) samples; false with fewer than 5.
bool fitLine(const std::vector<Eigen::Vector2d>& pts, double& a, double& b) {
  double sy = 0, sh = 0, syy = 0, syh = 0;
  const double n = static_cast<double>(pts.size());
  for (const Eigen::Vector2d& p : pts) {
    sy += p.y();
    sh += p.x();
    syy += p.y() * p.y();
    syh += p.y() * p.x();
  }
  const double den = n * syy - sy * sy;
  if (pts.size() < 5 || std::abs(den) < 1e-9) return false;
  b = (n * syh - sy * sh) / den;
  a = (sh - b * sy) / n;
  return true;
}

}  // namespace

int PlaneMask::colOf(double h) const {
  return std::clamp(static_cast<int>(std::floor((h - h0) / step)), 0, std::max(0, cols - 1));
}
int PlaneMask::rowOf(double y) const {
  return std::clamp(static_cast<int>(std::floor((y - y0) / step)), 0, std::max(0, rows - 1));
}
Eigen::Vector3d PlaneMask::world(double h, double y) const {
  return axis == 0 ? Eigen::Vector3d(h, y, offset) : Eigen::Vector3d(offset, y, h);
}

namespace {

// The empty grid of cells covering [hMin, hMax] x [yMin, yMax] on the plane.
PlaneMask emptyPlane(int axis, double offset, double hMin, double hMax, double yMin, double yMax,
                     double step) {
  PlaneMask m;
  m.axis = axis;
  m.offset = offset;
  m.h0 = hMin;
  m.y0 = yMin;
  m.step = step;
  m.cols = std::max(1, static_cast<int>(std::ceil((hMax - hMin) / step)));
  m.rows = std::max(1, static_cast<int>(std::ceil((yMax - yMin) / step)));
  m.cells.assign(static_cast<std::size_t>(m.cols) * m.rows, 0);
  return m;
}

}  // namespace

PlaneMask resampleMask(const ImageGray8& mask, const CameraModel& camera, int axis, double offset,
                       double hMin, double hMax, double yMin, double yMax, double step) {
  PlaneMask m = emptyPlane(axis, offset, hMin, hMax, yMin, yMax, step);
  // The pixel of a cell centre is projected exactly at every kNode-th cell and interpolated bilinearly in
  // between: the plane -> image map is smooth (near-affine for a plane facing the camera, plus the lens
  // distortion), so the interpolation stays far below a pixel while projecting 64 times fewer points.
  constexpr int kNode = 8;
  const int nc = (m.cols + kNode - 1) / kNode + 1, nr = (m.rows + kNode - 1) / kNode + 1;
  std::vector<Eigen::Vector2d> node(static_cast<std::size_t>(nc) * nr);
  std::vector<std::uint8_t> nodeOk(node.size(), 0);
  for (int j = 0; j < nr; ++j) {
    for (int i = 0; i < nc; ++i) {
      auto p = camera.project(m.world(m.hOf(i * kNode), m.yOf(j * kNode)));
      if (!p) continue;
      node[j * nc + i] = *p;
      nodeOk[j * nc + i] = 1;
    }
  }
  for (int r = 0; r < m.rows; ++r) {
    const int j = r / kNode;
    const double fy = static_cast<double>(r - j * kNode) / kNode;
    for (int c = 0; c < m.cols; ++c) {
      const int i = c / kNode;
      const std::size_t n00 = static_cast<std::size_t>(j) * nc + i, n01 = n00 + 1, n10 = n00 + nc,
                        n11 = n10 + 1;
      Eigen::Vector2d px;
      if (nodeOk[n00] && nodeOk[n01] && nodeOk[n10] && nodeOk[n11]) {
        const double fx = static_cast<double>(c - i * kNode) / kNode;
        px =
            (1 - fy) * ((1 - fx) * node[n00] + fx * node[n01]) + fy * ((1 - fx) * node[n10] + fx * node[n11]);
      } else {
        auto p = camera.project(m.world(m.hOf(c), m.yOf(r)));
        if (!p) continue;
        px = *p;
      }
      const int u = static_cast<int>(std::floor(px.x())), v = static_cast<int>(std::floor(px.y()));
      if (mask.contains(u, v) && mask.at(u, v)) m.cells[r * m.cols + c] = 1;
    }
  }
  return m;
}

PlaneMask meshOnPlane(const Mesh& mesh, const Eigen::Vector3d& eye, int axis, double offset, double hMin,
                      double hMax, double yMin, double yMax, double step) {
  PlaneMask m = emptyPlane(axis, offset, hMin, hMax, yMin, yMax, step);
  // Each vertex moves along its ray from the eye onto the plane; cells are filled by their centres, as
  // resampleMask samples the image at the projections of the cell centres.
  const int k = axis == 0 ? 2 : 0;  // the plane's normal axis
  const int hAxis = axis == 0 ? 0 : 2;
  constexpr int kShift = 4;
  std::vector<cv::Point> cell(mesh.positions.size());
  std::vector<std::uint8_t> valid(mesh.positions.size(), 0);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3d d = mesh.positions[i] - eye;
    if (std::abs(d[k]) < 1e-9) continue;
    const double t = (offset - eye[k]) / d[k];
    if (t <= 0) continue;
    const Eigen::Vector3d p = eye + t * d;
    const double c = (p[hAxis] - hMin) / step - 0.5, r = (p.y() - yMin) / step - 0.5;
    cell[i] = cv::Point(static_cast<int>(std::lround(c * (1 << kShift))),
                        static_cast<int>(std::lround(r * (1 << kShift))));
    valid[i] = 1;
  }
  cv::Mat img = cv::Mat::zeros(m.rows, m.cols, CV_8U);
  for (const Tri& t : mesh.triangles) {
    if (!valid[t[0]] || !valid[t[1]] || !valid[t[2]]) continue;
    const cv::Point pts[3] = {cell[t[0]], cell[t[1]], cell[t[2]]};
    cv::fillConvexPoly(img, pts, 3, cv::Scalar(1), cv::LINE_8, kShift);
  }
  m.cells.assign(img.datastart, img.dataend);
  return m;
}

PlaneMask viewPlane(const ImageGray8& mask, const CameraModel& cam, bool side, double step) {
  if (side) return resampleMask(mask, cam, 2, 0.0, -0.8, 0.8, -0.15, 2.3, step);
  return resampleMask(mask, cam, 0, 0.0, -1.2, 1.2, -0.15, 2.3, step);
}

PlaneMask viewPlaneOfMesh(const Mesh& mesh, const CameraModel& cam, bool side, double step) {
  if (side) return meshOnPlane(mesh, cam.centreWorld(), 2, 0.0, -0.8, 0.8, -0.15, 2.3, step);
  return meshOnPlane(mesh, cam.centreWorld(), 0, 0.0, -1.2, 1.2, -0.15, 2.3, step);
}

Eigen::Vector2d gridPhase(int i, int phases) {
  const int g = phases == 8 ? 3 : (phases == 4 ? 1 : 1);  // generators of the rank-1 lattices
  return {(i + 0.5) / phases, ((g * i) % phases + 0.5) / phases};
}

std::vector<PlaneMask> viewPlanesOfMesh(const Mesh& mesh, const CameraModel& cam, bool side, double step,
                                        int phases) {
  const int n = std::max(1, phases);
  const int axis = side ? 2 : 0, k = side ? 0 : 2, hAxis = side ? 2 : 0;
  const double hMin = side ? -0.8 : -1.2, hMax = side ? 0.8 : 1.2, yMin = -0.15, yMax = 2.3;
  std::vector<PlaneMask> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = gridPhase(i, n);
    out.push_back(emptyPlane(axis, 0.0, hMin - p.x() * step, hMax - p.x() * step, yMin - p.y() * step,
                             yMax - p.y() * step, step));
  }
  const int cols = out[0].cols, rows = out[0].rows;
  // The fine raster: cell step / n, origin half a coarse cell below (hMin, yMin). Coarse cell c of the phase
  // with offset (j + 0.5) / n has its centre at fine cell c n + (n - 1 - j).
  const double fine = step / n, f0h = hMin - 0.5 * step, f0y = yMin - 0.5 * step;
  const Eigen::Vector3d eye = cam.centreWorld();
  std::vector<Eigen::Vector2d> pts(mesh.positions.size());
  std::vector<std::uint8_t> valid(mesh.positions.size(), 0);
  double lo[2] = {1e18, 1e18}, hi[2] = {-1e18, -1e18};
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d d = mesh.positions[v] - eye;
    if (std::abs(d[k]) < 1e-9) continue;
    const double t = -eye[k] / d[k];
    if (t <= 0) continue;
    const Eigen::Vector3d q = eye + t * d;
    pts[v] = {(q[hAxis] - f0h) / fine, (q.y() - f0y) / fine};
    valid[v] = 1;
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min(lo[a], pts[v][a]);
      hi[a] = std::max(hi[a], pts[v][a]);
    }
  }
  // Only the fine cells under the mesh's bounding box are rastered (cells outside it stay empty).
  const int fw = cols * n + n, fh = rows * n + n;
  const int c0 = std::clamp(static_cast<int>(std::floor(lo[0])) - 1, 0, fw),
            r0 = std::clamp(static_cast<int>(std::floor(lo[1])) - 1, 0, fh);
  const int c1 = std::clamp(static_cast<int>(std::ceil(hi[0])) + 1, c0, fw),
            r1 = std::clamp(static_cast<int>(std::ceil(hi[1])) + 1, r0, fh);
  const int w = c1 - c0, h = r1 - r0;
  if (w <= 0 || h <= 0) return out;
  for (std::size_t v = 0; v < pts.size(); ++v)
    pts[v] -= Eigen::Vector2d(c0, r0);
  // A closed surface's silhouette is covered by its triangles facing the eye alone (every ray into the body
  // enters through one): the others are not rastered. Which sign faces the eye depends on the plane's
  // handedness, not on the triangle, so one sign is kept.
  std::vector<Tri> facing;
  facing.reserve(mesh.triangles.size() / 2 + 1);
  for (const Tri& t : mesh.triangles) {
    if (!valid[t[0]] || !valid[t[1]] || !valid[t[2]]) continue;
    const Eigen::Vector2d e1 = pts[t[1]] - pts[t[0]], e2 = pts[t[2]] - pts[t[0]];
    if (e1.x() * e2.y() - e1.y() * e2.x() > 0) facing.push_back(t);
  }
  std::vector<std::uint8_t> cells;
  fillTriangles(pts, valid, facing, w, h, 1, cells);
  for (int i = 0; i < n; ++i) {
    PlaneMask& m = out[i];
    const Eigen::Vector2d p = gridPhase(i, n);
    const int jh = n - 1 - static_cast<int>(std::lround(p.x() * n - 0.5));
    const int jy = n - 1 - static_cast<int>(std::lround(p.y() * n - 0.5));
    // The coarse cells whose centres lie in the rastered box: fine index c n + j - c0 in [0, w).
    auto first = [n](int from, int j) { return std::max(0, (from - j + n - 1) / n); };
    auto last = [n](int to, int j) { return to >= j ? (to - j) / n : -1; };
    const int ra = first(r0, jy), rb = std::min(m.rows - 1, last(r0 + h - 1, jy));
    const int ca = first(c0, jh), cb = std::min(m.cols - 1, last(c0 + w - 1, jh));
    for (int r = ra; r <= rb; ++r) {
      const std::uint8_t* src = cells.data() + static_cast<std::size_t>(r * n + jy - r0) * w + (jh - c0);
      std::uint8_t* dst = m.cells.data() + static_cast<std::size_t>(r) * m.cols;
      for (int c = ca; c <= cb; ++c)
        dst[c] = src[c * n];
    }
  }
  return out;
}

const PlaneFeature* findFeature(const std::vector<PlaneFeature>& features, const std::string& name) {
  for (const PlaneFeature& f : features)
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<PlaneFeature> detectFrontFeatures(const PlaneMask& m) {
  std::vector<PlaneFeature> out;
  const Rows rows = runsOf(m);
  int top = -1, bottom = -1;
  for (int r = 0; r < m.rows; ++r) {
    if (rows[r].empty()) continue;
    if (bottom < 0) bottom = r;
    top = r;
  }
  if (top < 0 || top - bottom < 20) return out;
  auto add = [&](const std::string& name, double c, double r, double conf) {
    out.push_back({name, Eigen::Vector2d(m.h0 + (c + 0.5) * m.step, m.y0 + (r + 0.5) * m.step), conf});
  };
  const double H = top - bottom;  // rows
  auto rowAtFrac = [&](double f) { return std::clamp(static_cast<int>(bottom + f * H), bottom, top); };
  // Body centre column at the pelvis.
  double xc = m.colOf(0.0);
  if (const Run* pel = runAt(rows[rowAtFrac(0.56)], xc)) xc = pel->mid();
  const int cc = static_cast<int>(std::lround(xc));
  add("top_of_head", runAt(rows[top], xc)->mid(), top, 0.95);
  add("sole", xc, bottom, 0.9);
  // Crotch: first occupied cell above the floor on the centre column.
  int crotch = -1;
  for (int r = bottom; r <= rowAtFrac(0.7); ++r) {
    if (m.at(cc, r)) {
      crotch = r;
      break;
    }
  }
  double crotchConf = 0.9;
  if (crotch < rowAtFrac(0.3)) {
    crotch = rowAtFrac(0.47);
    crotchConf = 0.2;
  }
  add("crotch", xc, crotch, crotchConf);
  struct Side {
    int armpit = -1;
    double armpitConf = 0.9;
    Eigen::Vector2d acromion, wrist, elbow, fingertip;  // columns, rows
    bool arm = false;
  };
  Side side[2];
  for (int si = 0; si < 2; ++si) {
    const int s = si == 0 ? 1 : -1;
    const std::string p = si == 0 ? "l_" : "r_";
    Side& S = side[si];
    // The first block (going up from the crotch) of rows where the arm is apart from the torso; its top
    // row is the armpit (above it the arm joins the shoulder; the shoulders' tops beside the neck are a
    // later block and are not taken).
    const int minBlock = std::max(3, static_cast<int>(0.04 / m.step));
    int blockStart = -1;
    for (int r = crotch + 1; r <= rowAtFrac(0.9); ++r) {
      const Run* t = runAt(rows[r], xc);
      const bool lateral = t && lateralRun(rows[r], *t, s);
      if (lateral) {
        if (blockStart < 0) blockStart = r;
        S.armpit = r;
      } else if (blockStart >= 0) {
        if (r - blockStart >= minBlock) break;
        blockStart = -1;
        S.armpit = -1;
      }
    }
    if (S.armpit < 0) {
      S.armpit = rowAtFrac(0.72);
      S.armpitConf = 0.2;
    }
    const Run* torso = runAt(rows[S.armpit], xc);
    const double hIn = s > 0 ? torso->b : torso->a;
    const Run* lat = lateralRun(rows[S.armpit], *torso, s);
    const double hOut = lat ? (s > 0 ? lat->b : lat->a) : hIn + s * 0.04 / m.step;
    add(p + "armpit", hIn, S.armpit, S.armpitConf);
    const int ca = static_cast<int>(std::lround(0.5 * (hIn + hOut)));
    int ya = S.armpit;
    for (int r = S.armpit; r <= top; ++r)
      if (m.at(ca, r)) ya = r;
    S.acromion = {static_cast<double>(ca), static_cast<double>(ya)};
    add(p + "acromion", ca, ya, S.armpitConf);
    // Upper-arm direction from the silhouette's outer edge on this side (the arm is always the outermost
    // part there, also when it touches the torso): a line through the edge below the shoulder's round,
    // over the rows the upper arm spans at the angle found (three rounds from 30 degrees).
    {
      double angle = 30.0 * M_PI / 180.0, ea = 0, eb = 0;
      bool okEdge = false;
      int r0 = 0, r1 = 0;
      for (int round = 0; round < 3; ++round) {
        r0 = static_cast<int>(ya - 0.035 * H);
        r1 = static_cast<int>(ya - (0.035 + 0.12 * std::cos(angle)) * H);
        std::vector<Eigen::Vector2d> edge;
        for (int r = std::min(r0, top); r >= std::max(r1, bottom); --r) {
          if (rows[r].empty()) continue;
          edge.push_back({s > 0 ? rows[r].back().b + 0.5 : rows[r].front().a - 0.5, static_cast<double>(r)});
        }
        if (!fitLine(edge, ea, eb)) break;
        okEdge = true;
        angle = std::clamp(std::atan(-s * eb), 0.0, 80.0 * M_PI / 180.0);
      }
      if (okEdge) {
        add(p + "arm_edge_top", ea + eb * r0, r0, 0.7);
        add(p + "arm_edge_bottom", ea + eb * r1, r1, 0.7);
        // The forearm's outer edge: the rows below the elbow (at 0.2 H along the upper arm) down to the
        // wrist, with the forearm's own angle (three rounds from the upper arm's).
        const int f0 = static_cast<int>(ya - 0.21 * std::cos(angle) * H);
        double fAngle = angle, fa = 0, fb = 0;
        int f1 = f0;
        bool okFore = false;
        for (int round = 0; round < 3; ++round) {
          f1 = static_cast<int>(f0 - 0.1 * std::cos(fAngle) * H);
          std::vector<Eigen::Vector2d> edge;
          // The edge ends where it jumps (the hand ends, the hip or thigh takes over).
          const double maxJump = std::max(2.0, 0.012 / m.step);
          for (int r = std::min(f0, top); r >= std::max(f1, bottom); --r) {
            if (rows[r].empty()) break;
            const double e = s > 0 ? rows[r].back().b + 0.5 : rows[r].front().a - 0.5;
            if (!edge.empty() && std::abs(e - edge.back().x()) > maxJump) break;
            edge.push_back({e, static_cast<double>(r)});
          }
          if (edge.size() < static_cast<std::size_t>(0.04 * H)) break;
          if (!fitLine(edge, fa, fb)) break;
          okFore = true;
          fAngle = std::clamp(std::atan(-s * fb), 0.0, 80.0 * M_PI / 180.0);
        }
        if (okFore) {
          add(p + "forearm_edge_top", fa + fb * f0, f0, 0.5);
          add(p + "forearm_edge_bottom", fa + fb * f1, f1, 0.5);
        }
      }
    }
    // Arm samples: lateral runs from the armpit down.
    struct Sample {
      Eigen::Vector2d mid;
      double width;
      Eigen::Vector2d outer;
    };
    std::vector<Sample> arm;
    for (int r = S.armpit; r >= bottom; --r) {
      // Below the crotch the body beside the hand is the leg on this side (not the other leg).
      const Run* t = r >= crotch ? runAt(rows[r], xc) : legRunOf(rows[r], xc, s);
      const Run* l = t ? lateralRun(rows[r], *t, s) : nullptr;
      if (!l) {
        if (arm.size() > 5) break;
        continue;
      }
      arm.push_back({Eigen::Vector2d(l->mid(), r), static_cast<double>(l->width()),
                     Eigen::Vector2d(s > 0 ? l->b : l->a, r)});
    }
    if (arm.size() < 10) {
      // Arms against the body: proportions only.
      S.wrist = {hIn + s * 0.03 / m.step, static_cast<double>(rowAtFrac(0.48))};
      S.elbow = 0.5 * (S.acromion + S.wrist);
      S.fingertip = {S.wrist.x(), static_cast<double>(rowAtFrac(0.40))};
      add(p + "elbow", S.elbow.x(), S.elbow.y(), 0.1);
      add(p + "wrist", S.wrist.x(), S.wrist.y(), 0.1);
      add(p + "fingertip", S.fingertip.x(), S.fingertip.y(), 0.1);
      continue;
    }
    S.arm = true;
    double far = -1;
    for (const Sample& a : arm) {
      for (const Eigen::Vector2d& q : {a.outer, a.mid}) {
        const double d = (q - S.acromion).norm();
        if (d > far) {
          far = d;
          S.fingertip = q;
        }
      }
    }
    const Eigen::Vector2d axis = (S.fingertip - S.acromion) / std::max(1e-9, far);
    const double cosTilt = std::max(0.3, std::abs(axis.y()));
    double bestW = 1e18;
    S.wrist = S.acromion + 0.7 * far * axis;
    for (const Sample& a : arm) {
      const double t = (a.mid - S.acromion).dot(axis) / far;
      if (t < 0.62 || t > 0.88) continue;
      const double w = a.width * cosTilt;
      if (w < bestW) {
        bestW = w;
        S.wrist = a.mid;
      }
    }
    // The same band's samples weighted by exp(-(width - narrowest) / cell), their centroid: the narrowest
    // single sample jumps between rows (often centimetres apart along the arm) when the outline moves by a
    // fraction of a cell, its centroid does not (posture estimation measures the arm's length with it).
    Eigen::Vector2d wristSum = Eigen::Vector2d::Zero();
    double wristWeight = 0;
    for (const Sample& a : arm) {
      const double t = (a.mid - S.acromion).dot(axis) / far;
      if (t < 0.62 || t > 0.88) continue;
      const double weight = std::exp(-(a.width * cosTilt - bestW));
      wristSum += weight * a.mid;
      wristWeight += weight;
    }
    const Eigen::Vector2d wristCentroid = wristWeight > 0 ? Eigen::Vector2d(wristSum / wristWeight) : S.wrist;
    const double tw = (S.wrist - S.acromion).norm();
    const Eigen::Vector2d aw = (S.wrist - S.acromion) / std::max(1e-9, tw);
    // The elbow: the centreline sample at 55% of the way to the wrist (a forward bend does not show as a
    // kink in the front view, only as a shorter forearm).
    double bestT = 1e18;
    S.elbow = S.acromion + 0.55 * tw * aw;
    for (const Sample& a : arm) {
      const double t = (a.mid - S.acromion).dot(aw) / tw;
      if (std::abs(t - 0.55) < bestT) {
        bestT = std::abs(t - 0.55);
        S.elbow = a.mid;
      }
    }
    add(p + "elbow", S.elbow.x(), S.elbow.y(), 0.5);
    // Arm axis: a least-squares line h = a + b y through the centreline samples between 15% and 90% of the
    // way to the wrist (its band's centroid: the samples taken do not jump with the narrowest one), reported
    // at its two ends (independent of where the acromion was put).
    {
      const double tc = std::max(1e-9, (wristCentroid - S.acromion).norm());
      const Eigen::Vector2d ac = (wristCentroid - S.acromion) / tc;
      double sy = 0, sh = 0, syy = 0, syh = 0, n = 0, yTop = -1e18, yBot = 1e18;
      for (const Sample& a : arm) {
        const double t = (a.mid - S.acromion).dot(ac) / tc;
        if (t < 0.15 || t > 0.9) continue;
        sy += a.mid.y();
        sh += a.mid.x();
        syy += a.mid.y() * a.mid.y();
        syh += a.mid.y() * a.mid.x();
        n += 1;
        yTop = std::max(yTop, a.mid.y());
        yBot = std::min(yBot, a.mid.y());
      }
      const double den = n * syy - sy * sy;
      if (n >= 5 && std::abs(den) > 1e-9) {
        const double b = (n * syh - sy * sh) / den, a0 = (sh - b * sy) / n;
        add(p + "arm_axis_top", a0 + b * yTop, yTop, 0.6);
        add(p + "arm_axis_bottom", a0 + b * yBot, yBot, 0.6);
      }
    }
    add(p + "wrist", S.wrist.x(), S.wrist.y(), 0.7);
    add(p + "wrist_centroid", wristCentroid.x(), wristCentroid.y(), 0.6);
    add(p + "fingertip", S.fingertip.x(), S.fingertip.y(), 0.8);
  }
  const int armpit = (side[0].armpit + side[1].armpit) / 2;
  const int acro = static_cast<int>((side[0].acromion.y() + side[1].acromion.y()) / 2);
  // Neck: narrowest central run between the shoulders and the middle of the head.
  {
    int best = -1, bw = 1 << 30;
    const int hi = static_cast<int>(top - 0.35 * (top - acro));
    for (int r = acro; r <= hi; ++r) {
      const Run* t = runAt(rows[r], xc);
      if (t && t->width() < bw) {
        bw = t->width();
        best = r;
      }
    }
    if (best >= 0) {
      const Run* t = runAt(rows[best], xc);
      add("neck_l", t->b, best, 0.8);
      add("neck_r", t->a, best, 0.8);
    }
  }
  // Waist (narrowest) and hips (widest) of the central run.
  {
    const int lo = static_cast<int>(crotch + 0.3 * (armpit - crotch));
    const int hi = static_cast<int>(armpit - 0.2 * (armpit - crotch));
    int best = -1, bw = 1 << 30;
    for (int r = lo; r <= hi; ++r) {
      const Run* t = runAt(rows[r], xc);
      if (t && t->width() < bw) {
        bw = t->width();
        best = r;
      }
    }
    if (best >= 0) {
      const Run* t = runAt(rows[best], xc);
      add("waist_l", t->b, best, 0.6);
      add("waist_r", t->a, best, 0.6);
    }
    const int hhi = static_cast<int>(crotch + 0.3 * (armpit - crotch));
    best = -1;
    bw = 0;
    for (int r = crotch; r <= hhi; ++r) {
      const Run* t = runAt(rows[r], xc);
      if (t && t->width() > bw) {
        bw = t->width();
        best = r;
      }
    }
    if (best >= 0) {
      const Run* t = runAt(rows[best], xc);
      add("hip_l", t->b, best, 0.6);
      add("hip_r", t->a, best, 0.6);
    }
  }
  // Legs: the run on each side of the centre below the crotch.
  for (int si = 0; si < 2; ++si) {
    const int s = si == 0 ? 1 : -1;
    const std::string p = si == 0 ? "l_" : "r_";
    auto legRun = [&](int r) -> const Run* {
      const Run* best = nullptr;
      for (const Run& run : rows[r]) {
        const double mid = run.mid();
        if ((mid - xc) * s <= 0) continue;
        if (!best || std::abs(mid - xc) < std::abs(best->mid() - xc)) best = &run;
      }
      return best;
    };
    int ankle = -1, bw = 1 << 30;
    for (int r = rowAtFrac(0.035); r <= rowAtFrac(0.11); ++r) {
      const Run* l = legRun(r);
      if (l && l->width() < bw) {
        bw = l->width();
        ankle = r;
      }
    }
    if (ankle < 0) continue;
    // Reported at the centroid of the rows weighted by exp(-(width - narrowest) / cell), as the wrist: the
    // narrowest single row jumps along the shin when the outline moves by a fraction of a cell.
    {
      double sc = 0, sr = 0, sw = 0;
      for (int r = rowAtFrac(0.035); r <= rowAtFrac(0.11); ++r) {
        const Run* l = legRun(r);
        if (!l) continue;
        const double weight = std::exp(-static_cast<double>(l->width() - bw));
        sc += weight * l->mid();
        sr += weight * r;
        sw += weight;
      }
      add(p + "ankle", sc / sw, sr / sw, 0.6);
    }
    const int knee = static_cast<int>(ankle + 0.45 * (crotch - ankle));
    if (const Run* l = legRun(knee)) add(p + "knee", l->mid(), knee, 0.5);
    const int thigh = std::max(ankle, crotch - static_cast<int>(0.06 * H));
    if (const Run* l = legRun(thigh)) add(p + "thigh", l->mid(), thigh, 0.6);
  }
  return out;
}

std::vector<PlaneFeature> detectSideFeatures(const PlaneMask& m, const std::vector<PlaneFeature>& front) {
  std::vector<PlaneFeature> out;
  const Rows rows = runsOf(m);
  int top = -1, bottom = -1;
  for (int r = 0; r < m.rows; ++r) {
    if (rows[r].empty()) continue;
    if (bottom < 0) bottom = r;
    top = r;
  }
  if (top < 0 || top - bottom < 20) return out;
  auto frontY = [&](const std::string& name, double fallbackFrac) {
    const PlaneFeature* f = findFeature(front, name);
    return f ? m.rowOf(f->hy.y()) : static_cast<int>(bottom + fallbackFrac * (top - bottom));
  };
  auto add = [&](const std::string& name, double c, double r, double conf) {
    out.push_back({name, Eigen::Vector2d(m.h0 + (c + 0.5) * m.step, m.y0 + (r + 0.5) * m.step), conf});
  };
  // Front (max column) and back (min column) extremes of a band of rows.
  auto extreme = [&](const std::string& name, int lo, int hi, bool wantFront, double conf) {
    lo = std::clamp(lo, bottom, top);
    hi = std::clamp(hi, bottom, top);
    int bestR = -1;
    double bestC = wantFront ? -1e18 : 1e18;
    for (int r = lo; r <= hi; ++r) {
      if (rows[r].empty()) continue;
      const double c = wantFront ? rows[r].back().b : rows[r].front().a;
      if (wantFront ? c > bestC : c < bestC) {
        bestC = c;
        bestR = r;
      }
    }
    if (bestR >= 0) add(name, bestC, bestR, conf);
  };
  const int crotch = frontY("crotch", 0.47), armpit = frontY("l_armpit", 0.72);
  const int waist = frontY("waist_l", 0.6), neck = frontY("neck_l", 0.84);
  const int acro = frontY("l_acromion", 0.81);
  const int cm = static_cast<int>(std::lround(0.01 / m.step));
  add("top_of_head", rows[top].front().mid(), top, 0.95);
  extreme("chest", armpit - 10 * cm, armpit + 4 * cm, true, 0.6);
  extreme("back", armpit - 6 * cm, acro, false, 0.6);
  extreme("belly", crotch + 5 * cm, waist + 4 * cm, true, 0.5);
  extreme("buttock", crotch - 2 * cm, crotch + 15 * cm, false, 0.6);
  extreme("heel", bottom, bottom + 4 * cm, false, 0.7);
  extreme("toe_tip", bottom, bottom + 3 * cm, true, 0.7);
  extreme("neck_front", neck, neck, true, 0.6);
  extreme("neck_back", neck, neck, false, 0.6);
  extreme("nose_tip", neck + 8 * cm, top - 8 * cm, true, 0.5);
  // The most forward point at the height of the hands (forearms bent forward stick out of the body).
  if (findFeature(front, "l_fingertip") && findFeature(front, "l_wrist")) {
    const int lo = m.rowOf(findFeature(front, "l_fingertip")->hy.y()) - 4 * cm;
    const int hi = m.rowOf(findFeature(front, "l_wrist")->hy.y()) + 3 * cm;
    extreme("hand_front", lo, hi, true, 0.4);
  }
  // Chin: the largest forward step of the front profile between the neck and the nose.
  const PlaneFeature* nose = findFeature(out, "nose_tip");
  if (nose) {
    const int nr = m.rowOf(nose->hy.y());
    int best = -1;
    double bestStep = 0;
    for (int r = neck + 1; r < nr; ++r) {
      if (rows[r].empty() || rows[r - 1].empty()) continue;
      const double step = rows[r].back().b - rows[r - 1].back().b;
      if (step > bestStep) {
        bestStep = step;
        best = r;
      }
    }
    if (best >= 0) add("chin", rows[best].back().b, best, 0.4);
  }
  return out;
}

std::vector<PlaneFeature> detectProfileFeatures(const PlaneMask& m, double neckY) {
  std::vector<PlaneFeature> out;
  const Rows rows = runsOf(m);
  int top = -1, bottom = -1;
  for (int r = 0; r < m.rows; ++r) {
    if (rows[r].empty()) continue;
    if (bottom < 0) bottom = r;
    top = r;
  }
  if (top < 0 || top - bottom < 20) return out;
  auto add = [&](const std::string& name, double c, double r, double conf) {
    out.push_back({name, Eigen::Vector2d(m.h0 + (c + 0.5) * m.step, m.y0 + (r + 0.5) * m.step), conf});
  };
  auto frontCol = [&](int r) { return rows[r].empty() ? -1e18 : static_cast<double>(rows[r].back().b); };
  const int cm = static_cast<int>(std::lround(0.01 / m.step));
  const int neck = std::clamp(m.rowOf(neckY), bottom, top);
  int nose = -1;
  double nc = -1e18;
  for (int r = std::min(top, neck + 6 * cm); r <= top; ++r) {
    if (frontCol(r) > nc) {
      nc = frontCol(r);
      nose = r;
    }
  }
  if (nose < 0) return out;
  add("nose_tip", nc, nose, 0.7);
  add("neck_front", frontCol(neck), neck, 0.5);
  // Chin: going down from the nose, the last row before the profile falls back to the neck line.
  const double neckC = frontCol(neck);
  int chin = -1;
  for (int r = nose - cm; r > neck; --r) {
    if (frontCol(r) < neckC + 0.35 * (nc - neckC)) {
      chin = r + 1;
      break;
    }
  }
  if (chin > 0) {
    add("chin", frontCol(chin), chin, 0.5);
    // Lips: the most forward row in the lower two thirds between nose and chin.
    int lips = -1;
    double lc = -1e18;
    for (int r = chin + 1; r < nose - (nose - chin) / 3; ++r) {
      if (frontCol(r) > lc) {
        lc = frontCol(r);
        lips = r;
      }
    }
    if (lips > 0) add("lips", lc, lips, 0.4);
  }
  int fore = -1;
  double fc = -1e18;
  for (int r = nose + 4 * cm; r <= std::min(top, nose + 9 * cm); ++r) {
    if (frontCol(r) > fc) {
      fc = frontCol(r);
      fore = r;
    }
  }
  if (fore > 0) add("forehead", fc, fore, 0.5);
  // Top of the head: the middle of the top row; back of the head: the rearmost row from the nose up.
  add("top_of_head", 0.5 * (rows[top].front().a + rows[top].back().b), top, 0.5);
  int back = -1;
  double bc = 1e18;
  for (int r = nose; r <= top - cm; ++r) {
    if (!rows[r].empty() && rows[r].front().a < bc) {
      bc = rows[r].front().a;
      back = r;
    }
  }
  if (back >= 0) add("back_of_head", bc, back, 0.5);
  return out;
}

}  // namespace station::photo
