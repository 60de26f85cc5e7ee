// Scan files: binary little-endian PLY with per-vertex confidence and view count (and colour when the scan
// has one: an imported scanner's file).
#include <bit>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "acquisition/fusion/fusion.h"
#include "core/fs.h"

namespace station::acquisition {
namespace {

static_assert(std::endian::native == std::endian::little, "scan PLY I/O assumes a little-endian host");

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// Size in bytes of a PLY scalar type name, 0 when unknown.
std::size_t typeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// Reads a scalar of PLY type `t` at `p` as double.
double readScalar(const char* p, const std::string& t) {
  if (t == "char" || t == "int8") return static_cast<double>(*reinterpret_cast<const std::int8_t*>(p));
  if (t == "uchar" || t == "uint8") return static_cast<double>(*reinterpret_cast<const std::uint8_t*>(p));
  const auto get = [p]<class T>(T) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return static_cast<double>(v);
  };
  if (t == "short" || t == "int16") return get(std::int16_t{});
  if (t == "ushort" || t == "uint16") return get(std::uint16_t{});
  if (t == "int" || t == "int32") return get(std::int32_t{});
  if (t == "uint" || t == "uint32") return get(std::uint32_t{});
  if (t == "float" || t == "float32") return get(float{});
  return get(double{});
}

struct Property {
  std::string name;
  std::string type;
  std::string countType;  // list properties only
  bool list = false;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

}  // namespace

Status writeScan(const std::filesystem::path& plyPath, const Scan& scan) {
  const Mesh& m = scan.mesh;
  const std::size_t n = m.vertexCount();
  if (scan.confidence.size() != n || scan.viewCount.size() != n) {
    return Error(ErrorCode::kInvalidArgument,
                 "writeScan " + plyPath.string() + ": confidence (" + std::to_string(scan.confidence.size()) +
                     ") and viewCount (" + std::to_string(scan.viewCount.size()) +
                     ") must have one entry per vertex (" + std::to_string(n) + ")");
  }
  for (const Tri& t : m.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) {
      return Error(ErrorCode::kInvalidArgument,
                   "writeScan " + plyPath.string() + ": a triangle index is out of range");
    }
  }
  const bool normals = m.hasNormals();
  const bool colours = m.hasColours();
  std::string out;
  out += "ply\nformat binary_little_endian 1.0\ncomment station scan (acquisition/fusion)\n";
  out += "element vertex " + std::to_string(n) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  out += "property float confidence\nproperty uchar views\n";
  if (colours) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(m.triangleCount()) + "\n";
  out += "property list uchar uint vertex_indices\nend_header\n";
  out.reserve(out.size() + n * 29 + m.triangleCount() * 13);
  for (std::size_t v = 0; v < n; ++v) {
    for (int i = 0; i < 3; ++i)
      put(out, static_cast<float>(m.positions[v][i]));
    if (normals) {
      for (int i = 0; i < 3; ++i)
        put(out, m.normals[v][i]);
    }
    put(out, scan.confidence[v]);
    put(out, scan.viewCount[v]);
    if (colours) {
      for (int i = 0; i < 3; ++i)
        put(out, m.colours[v][i]);
    }
  }
  for (const Tri& t : m.triangles) {
    put(out, std::uint8_t{3});
    for (int i = 0; i < 3; ++i)
      put(out, static_cast<std::uint32_t>(t[i]));
  }
  return writeFileAtomic(plyPath, out);
}

Result<Scan> readScan(const std::filesystem::path& plyPath) {
  STATION_ASSIGN_OR_RETURN(std::string data, readFile(plyPath));
  const std::string name = "readScan " + plyPath.string();
  const auto fail = [&](const std::string& what) { return Error(ErrorCode::kParse, name + ": " + what); };
  const std::size_t headerEnd = data.find("end_header\n");
  if (data.rfind("ply\n", 0) != 0 || headerEnd == std::string::npos) {
    return fail("not a PLY file (no 'ply' magic or no end_header)");
  }
  std::istringstream header(data.substr(0, headerEnd));
  std::string line;
  std::vector<Element> elements;
  bool binaryLe = false;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      binaryLe = fmt == "binary_little_endian";
    } else if (word == "element") {
      Element e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) return fail("property before any element");
      Property p;
      ls >> p.type;
      if (p.type == "list") {
        p.list = true;
        ls >> p.countType >> p.type;
      }
      ls >> p.name;
      if (typeSize(p.type) == 0 || (p.list && typeSize(p.countType) == 0)) {
        return fail("unknown property type in '" + line + "'");
      }
      elements.back().properties.push_back(p);
    }
  }
  if (!binaryLe) return fail("only binary_little_endian scans are read; write it with writeScan");
  Scan scan;
  std::size_t offset = headerEnd + std::strlen("end_header\n");
  bool sawVertex = false;
  for (const Element& e : elements) {
    if (e.name == "vertex") {
      sawVertex = true;
      int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ic = -1, iv = -1, ir = -1, ig = -1,
          ib = -1;
      std::size_t stride = 0;
      std::vector<std::size_t> offsets;
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const Property& p = e.properties[i];
        if (p.list) return fail("list property '" + p.name + "' in vertex element is not supported");
        offsets.push_back(stride);
        stride += typeSize(p.type);
        const int ii = static_cast<int>(i);
        if (p.name == "x") ix = ii;
        if (p.name == "y") iy = ii;
        if (p.name == "z") iz = ii;
        if (p.name == "nx") inx = ii;
        if (p.name == "ny") iny = ii;
        if (p.name == "nz") inz = ii;
        if (p.name == "confidence") ic = ii;
        if (p.name == "views") iv = ii;
        if (p.name == "red") ir = ii;
        if (p.name == "green") ig = ii;
        if (p.name == "blue") ib = ii;
      }
      if (ix < 0 || iy < 0 || iz < 0) return fail("vertex element lacks x, y or z");
      if (ic < 0 || iv < 0) {
        return fail(
            "vertex element lacks 'confidence' or 'views': not a station scan (import it with importScan)");
      }
      if (stride == 0 || e.count > (data.size() - offset) / stride)
        return fail("file ends inside the vertex data");
      scan.mesh.positions.resize(e.count);
      scan.confidence.resize(e.count);
      scan.viewCount.resize(e.count);
      const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
      if (normals) scan.mesh.normals.resize(e.count);
      const bool colours = ir >= 0 && ig >= 0 && ib >= 0;
      if (colours) scan.mesh.colours.resize(e.count);
      const auto at = [&](const char* rec, int i) {
        return readScalar(rec + offsets[i], e.properties[i].type);
      };
      for (std::size_t v = 0; v < e.count; ++v) {
        const char* rec = data.data() + offset + v * stride;
        scan.mesh.positions[v] = Vec3(at(rec, ix), at(rec, iy), at(rec, iz));
        if (normals) scan.mesh.normals[v] = Vec3f(at(rec, inx), at(rec, iny), at(rec, inz)).cast<float>();
        scan.confidence[v] = static_cast<float>(at(rec, ic));
        scan.viewCount[v] = static_cast<std::uint8_t>(std::clamp(at(rec, iv), 0.0, 255.0));
        if (colours) {
          auto channel = [&](int i) { return static_cast<std::uint8_t>(std::clamp(at(rec, i), 0.0, 255.0)); };
          scan.mesh.colours[v] = Rgb8(channel(ir), channel(ig), channel(ib));
        }
      }
      offset += e.count * stride;
    } else if (e.name == "face") {
      if (e.properties.size() != 1 || !e.properties[0].list)
        return fail("face element must hold one index list");
      const Property& p = e.properties[0];
      const std::size_t cs = typeSize(p.countType), is = typeSize(p.type);
      scan.mesh.triangles.reserve(std::min<std::size_t>(e.count, data.size() / (cs + 3 * is)));
      for (std::size_t f = 0; f < e.count; ++f) {
        if (offset + cs > data.size()) return fail("file ends inside face " + std::to_string(f));
        const double k = readScalar(data.data() + offset, p.countType);
        offset += cs;
        if (k < 3 || k > 4096 || offset + static_cast<std::size_t>(k) * is > data.size()) {
          return fail("face " + std::to_string(f) + " has a bad corner count or is cut off");
        }
        std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
        for (auto& i : idx) {
          const double v = readScalar(data.data() + offset, p.type);
          offset += is;
          if (v < 0 || v >= static_cast<double>(scan.mesh.positions.size())) {
            return fail("face " + std::to_string(f) + " uses vertex " +
                        std::to_string(static_cast<long long>(v)) + " of " +
                        std::to_string(scan.mesh.positions.size()));
          }
          i = static_cast<std::uint32_t>(v);
        }
        for (std::size_t j = 1; j + 1 < idx.size(); ++j)
          scan.mesh.triangles.push_back(Tri(idx[0], idx[j], idx[j + 1]));
      }
    } else {
      return fail("unexpected element '" + e.name + "'");
    }
  }
  if (!sawVertex) return fail("no vertex element");
  if (!scan.mesh.hasNormals()) scan.mesh.normals = computeVertexNormals(scan.mesh);
  return scan;
}

}  // namespace station::acquisition
