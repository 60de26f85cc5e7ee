#include "acquisition/fusion/marching_cubes.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/parallel.h"

namespace station::acquisition::detail {
namespace {

// Cube corner c has offset (c & 1, (c >> 1) & 1, (c >> 2) & 1). Edge e joins kEdgeCorner[e][0] (lower) to
// kEdgeCorner[e][1] along axis kEdgeAxis[e].
struct CubeEdges {
  std::array<std::array<int, 2>, 12> corner{};
  std::array<int, 12> axis{};
  CubeEdges() {
    int e = 0;
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 8; ++c) {
        if ((c >> a) & 1) continue;
        corner[e] = {c, c | (1 << a)};
        axis[e] = a;
        ++e;
      }
    }
  }
  int find(int c0, int c1) const {
    for (int e = 0; e < 12; ++e) {
      if ((corner[e][0] == c0 && corner[e][1] == c1) || (corner[e][0] == c1 && corner[e][1] == c0)) return e;
    }
    return -1;
  }
};

const CubeEdges& cubeEdges() {
  static const CubeEdges edges;
  return edges;
}

Eigen::Vector3d cornerOffset(int c) {
  return Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1);
}

// Derives the polygons of one case: on every face the crossing edges are paired (four crossings: the two
// edges at each inside corner), each pair is oriented so the inside corner of its first edge lies on the
// right seen from outside the cube, and the pairs chain into loops around the cube.
std::vector<std::vector<int>> deriveCase(int caseIndex) {
  const CubeEdges& ce = cubeEdges();
  const auto inside = [&](int c) { return ((caseIndex >> c) & 1) != 0; };
  std::array<int, 12> next;
  next.fill(-1);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // Face corners in cyclic order.
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const int base = side << axis;
      const std::array<int, 4> fc = {base, base | (1 << a1), base | (1 << a1) | (1 << a2), base | (1 << a2)};
      std::array<int, 4> fe;
      for (int i = 0; i < 4; ++i)
        fe[i] = ce.find(fc[i], fc[(i + 1) % 4]);
      std::vector<int> crossing;
      for (int i = 0; i < 4; ++i) {
        if (inside(fc[i]) != inside(fc[(i + 1) % 4])) crossing.push_back(i);
      }
      std::vector<std::pair<int, int>> pairs;
      if (crossing.size() == 2) {
        pairs.push_back({fe[crossing[0]], fe[crossing[1]]});
      } else if (crossing.size() == 4) {
        for (int i = 0; i < 4; ++i) {
          if (inside(fc[i])) pairs.push_back({fe[(i + 3) % 4], fe[i]});  // the two edges at corner i
        }
      }
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      normal[axis] = side ? 1.0 : -1.0;
      for (auto [ea, eb] : pairs) {
        const auto mid = [&](int e) -> Eigen::Vector3d {
          return 0.5 * (cornerOffset(ce.corner[e][0]) + cornerOffset(ce.corner[e][1]));
        };
        const Eigen::Vector3d pa = mid(ea), pb = mid(eb);
        const int inCorner = inside(ce.corner[ea][0]) ? ce.corner[ea][0] : ce.corner[ea][1];
        const double side3 = (pb - pa).cross(cornerOffset(inCorner) - pa).dot(normal);
        if (side3 < 0) {
          next[ea] = eb;
        } else {
          next[eb] = ea;
        }
      }
    }
  }
  std::vector<std::vector<int>> loops;
  std::array<bool, 12> used{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] < 0 || used[start]) continue;
    std::vector<int> loop;
    int e = start;
    while (e >= 0 && !used[e]) {
      used[e] = true;
      loop.push_back(e);
      e = next[e];
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

// True when two loop vertices that are not neighbours in the loop lie on one cube face (an ambiguous face):
// a fan diagonal between them could meet the neighbouring cell's diagonal, so the loop gets a centre vertex.
bool needsCentre(const std::vector<int>& loop) {
  const CubeEdges& ce = cubeEdges();
  const auto faceMask = [&](int e) {
    int mask = 0;  // bit 2*axis+side for every face containing the edge
    for (int a = 0; a < 3; ++a) {
      if (a == ce.axis[e]) continue;
      mask |= 1 << (2 * a + ((ce.corner[e][0] >> a) & 1));
    }
    return mask;
  };
  const std::size_t n = loop.size();
  if (n < 4) return false;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (faceMask(loop[i]) & faceMask(loop[j])) return true;
    }
  }
  return false;
}

struct CaseTable {
  std::array<std::vector<std::vector<int>>, 256> cases;
  std::array<std::vector<bool>, 256> centre;
  CaseTable() {
    for (int i = 0; i < 256; ++i) {
      cases[i] = deriveCase(i);
      for (const auto& loop : cases[i])
        centre[i].push_back(needsCentre(loop));
    }
  }
};

const CaseTable& caseTable() {
  static const CaseTable table;
  return table;
}

constexpr std::int64_t kOffset = 1 << 19;
constexpr std::uint64_t kMask = (1u << 20) - 1;

// Edge key: lower corner's global voxel coordinate (20 bits per axis) and the axis (2 bits).
std::uint64_t edgeKey(const Eigen::Vector3i& g, int axis) {
  const auto p = [](int v) { return static_cast<std::uint64_t>(v + kOffset) & kMask; };
  return p(g.x()) | (p(g.y()) << 20) | (p(g.z()) << 40) | (static_cast<std::uint64_t>(axis) << 60);
}

Eigen::Vector3i keyCoord(std::uint64_t k) {
  const auto u = [](std::uint64_t v) {
    return static_cast<int>(static_cast<std::int64_t>(v & kMask) - kOffset);
  };
  return {u(k), u(k >> 20), u(k >> 40)};
}

}  // namespace

const std::vector<std::vector<int>>& marchingCubesCase(int caseIndex) {
  return caseTable().cases[static_cast<std::size_t>(caseIndex & 255)];
}

ExtractedSurface extractSurface(const TsdfVolume& volume, const FusionOptions& o) {
  constexpr int kS = TsdfVolume::kBlockSide;
  const CubeEdges& ce = cubeEdges();
  marchingCubesCase(0);  // build the table before the threads start
  const float minWeight = static_cast<float>(std::max(o.minWeight, 1e-9));
  const float maxStep = static_cast<float>(o.maxTsdfStep);
  const bool carve = o.carve;
  const std::size_t blocks = volume.blockCount();
  // Triangles as edge keys, per block.
  std::vector<std::vector<std::uint64_t>> perBlock(blocks);
  // Centre vertices of loops with an ambiguous face: key, count, then the loop's edge keys.
  std::vector<std::vector<std::uint64_t>> perBlockCentres(blocks);
  parallelFor(blocks, 8, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      const Eigen::Vector3i bc = volume.blockCoord(b);
      std::array<const Voxel*, 8> nb;
      for (int i = 0; i < 8; ++i) {
        const long idx = volume.findBlock(bc + Eigen::Vector3i(i & 1, (i >> 1) & 1, (i >> 2) & 1));
        nb[i] = idx < 0 ? nullptr : volume.blockVoxels(static_cast<std::size_t>(idx));
      }
      std::vector<std::uint64_t>& out = perBlock[b];
      std::vector<std::uint64_t>& centres = perBlockCentres[b];
      for (int lz = 0; lz < kS; ++lz) {
        for (int ly = 0; ly < kS; ++ly) {
          for (int lx = 0; lx < kS; ++lx) {
            std::array<const Voxel*, 8> corner;
            bool complete = true;
            int caseIndex = 0;
            for (int c = 0; c < 8 && complete; ++c) {
              const int x = lx + (c & 1), y = ly + ((c >> 1) & 1), z = lz + ((c >> 2) & 1);
              const Voxel* blk = nb[(x >> 3) | ((y >> 3) << 1) | ((z >> 3) << 2)];
              if (!blk) {
                complete = false;
                break;
              }
              const Voxel* v = blk + (x & 7) + kS * ((y & 7) + kS * (z & 7));
              if (v->weight < minWeight || (carve && v->carved())) complete = false;
              corner[c] = v;
              if (v->tsdf < 0.0f) caseIndex |= 1 << c;
            }
            if (!complete || caseIndex == 0 || caseIndex == 255) continue;
            bool jump = false;
            for (int e = 0; e < 12; ++e) {
              const float a = corner[ce.corner[e][0]]->tsdf, bb = corner[ce.corner[e][1]]->tsdf;
              if ((a < 0.0f) != (bb < 0.0f) && std::abs(a - bb) > maxStep) jump = true;
            }
            if (jump) continue;
            const Eigen::Vector3i g = bc * kS + Eigen::Vector3i(lx, ly, lz);
            const auto& loops = caseTable().cases[static_cast<std::size_t>(caseIndex)];
            for (std::size_t li = 0; li < loops.size(); ++li) {
              const std::vector<int>& loop = loops[li];
              const auto key = [&](int e) {
                const int c0 = ce.corner[e][0];
                return edgeKey(g + Eigen::Vector3i(c0 & 1, (c0 >> 1) & 1, (c0 >> 2) & 1), ce.axis[e]);
              };
              if (caseTable().centre[static_cast<std::size_t>(caseIndex)][li]) {
                const std::uint64_t kc = edgeKey(g, 3) | (static_cast<std::uint64_t>(li) << 62);
                centres.push_back(kc);
                centres.push_back(loop.size());
                for (int e : loop)
                  centres.push_back(key(e));
                for (std::size_t i = 0; i < loop.size(); ++i) {
                  out.push_back(kc);
                  out.push_back(key(loop[i]));
                  out.push_back(key(loop[(i + 1) % loop.size()]));
                }
                continue;
              }
              const std::uint64_t k0 = key(loop[0]);
              for (std::size_t i = 1; i + 1 < loop.size(); ++i) {
                out.push_back(k0);
                out.push_back(key(loop[i]));
                out.push_back(key(loop[i + 1]));
              }
            }
          }
        }
      }
    }
  });
  std::vector<std::uint64_t> corners;
  std::size_t total = 0;
  for (const auto& v : perBlock)
    total += v.size();
  corners.reserve(total);
  for (auto& v : perBlock) {
    corners.insert(corners.end(), v.begin(), v.end());
    std::vector<std::uint64_t>().swap(v);
  }
  std::vector<std::uint64_t> keys = corners;
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  ExtractedSurface s;
  s.mesh.positions.resize(keys.size());
  s.sumCos.resize(keys.size());
  s.viewCount.resize(keys.size());
  const double vs = volume.voxelSize();
  parallelFor(keys.size(), 4096, [&](std::size_t k0, std::size_t k1) {
    for (std::size_t k = k0; k < k1; ++k) {
      const Eigen::Vector3i g = keyCoord(keys[k]);
      const int axis = static_cast<int>((keys[k] >> 60) & 3);
      if (axis == 3) continue;  // a loop centre, filled below
      Eigen::Vector3i g1 = g;
      g1[axis] += 1;
      const Voxel* a = volume.voxel(g);
      const Voxel* b = volume.voxel(g1);
      double t = 0.5;
      if (a && b && a->tsdf != b->tsdf) t = a->tsdf / static_cast<double>(a->tsdf - b->tsdf);
      t = std::clamp(t, 1e-3, 1.0 - 1e-3);
      Eigen::Vector3d p = g.cast<double>();
      p[axis] += t;
      s.mesh.positions[k] = p * vs;
      if (a && b) {
        s.sumCos[k] = static_cast<float>((1.0 - t) * a->sumCos + t * b->sumCos);
        s.viewCount[k] = t < 0.5 ? a->views : b->views;
      }
    }
  });
  // Loop centres: mean of their loop's vertices.
  const auto indexOf = [&](std::uint64_t key) {
    return static_cast<std::size_t>(std::lower_bound(keys.begin(), keys.end(), key) - keys.begin());
  };
  for (const auto& centres : perBlockCentres) {
    for (std::size_t i = 0; i < centres.size();) {
      const std::size_t c = indexOf(centres[i]);
      const std::size_t n = static_cast<std::size_t>(centres[i + 1]);
      Vec3 p = Vec3::Zero();
      double sumCos = 0;
      std::uint8_t views = 0;
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t v = indexOf(centres[i + 2 + j]);
        p += s.mesh.positions[v];
        sumCos += s.sumCos[v];
        views = std::max(views, s.viewCount[v]);
      }
      s.mesh.positions[c] = p / static_cast<double>(n);
      s.sumCos[c] = static_cast<float>(sumCos / static_cast<double>(n));
      s.viewCount[c] = views;
      i += 2 + n;
    }
  }
  s.mesh.triangles.resize(corners.size() / 3);
  parallelFor(s.mesh.triangles.size(), 8192, [&](std::size_t t0, std::size_t t1) {
    for (std::size_t t = t0; t < t1; ++t) {
      Tri tri;
      for (int i = 0; i < 3; ++i) {
        tri[i] = static_cast<std::uint32_t>(std::lower_bound(keys.begin(), keys.end(), corners[3 * t + i]) -
                                            keys.begin());
      }
      s.mesh.triangles[t] = tri;
    }
  });
  return s;
}

}  // namespace station::acquisition::detail
