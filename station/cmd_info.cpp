// `station info FILE`: what a mesh file holds, in the terms a booth operator checks first.
#include <cstdio>
#include <ostream>

#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "core/units.h"
#include "station/commands.h"
#include "station/exit_codes.h"

namespace station {
namespace {

struct InfoOptions {
  std::string file;
  std::string units = "auto";
  std::string up = "auto";
  bool json = false;
};

int runInfo(const InfoOptions& options, std::ostream& out, std::ostream& err) {
  auto mesh = readMesh(options.file);
  if (!mesh) {
    err << "station info: " << mesh.error().toString() << "\n";
    return exitCodeFor(mesh.error());
  }
  const Eigen::AlignedBox3d box = boundingBox(*mesh);
  const Eigen::Vector3d size = box.sizes();
  int upAxis = 1;
  if (options.up == "z")
    upAxis = 2;
  else if (options.up == "auto")
    size.maxCoeff(&upAxis);
  auto unit = resolveUnit(options.units, size[upAxis]);
  const EdgeReport edges = analyseEdges(*mesh);
  const Components components = connectedComponents(*mesh);
  const double metres = unit ? size[upAxis] * metresPerUnit(*unit) : 0.0;
  const char* axisName = upAxis == 0 ? "x" : (upAxis == 1 ? "y" : "z");
  char line[512];
  if (options.json) {
    std::snprintf(line, sizeof line,
                  "{\"file\":\"%s\",\"vertices\":%zu,\"triangles\":%zu,\"bbox_min\":[%.6g,%.6g,%.6g],"
                  "\"bbox_max\":[%.6g,%.6g,%.6g],\"up_axis\":\"%s\",\"unit\":\"%s\",\"height_m\":%.4f,"
                  "\"closed\":%s,\"boundary_edges\":%zu,\"non_manifold_edges\":%zu,\"components\":%zu}\n",
                  jsonEscape(options.file).c_str(), mesh->vertexCount(), mesh->triangleCount(), box.min().x(),
                  box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z(), axisName,
                  unit ? unitName(*unit) : "unknown", metres, edges.closed() ? "true" : "false",
                  edges.boundaryEdges, edges.nonManifoldEdges, components.count());
    out << line;
  } else {
    out << "file:        " << options.file << "\n";
    out << "vertices:    " << mesh->vertexCount() << "\n";
    out << "triangles:   " << mesh->triangleCount() << "\n";
    std::snprintf(line, sizeof line, "bounding box: [%.4g %.4g %.4g] .. [%.4g %.4g %.4g] (file units)\n",
                  box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z());
    out << line;
    if (unit) {
      std::snprintf(line, sizeof line, "height:      %.3f m along %s (unit: %s, %s)\n", metres, axisName,
                    unitName(*unit), options.units == "auto" ? "detected" : "given");
      out << line;
    } else {
      out << "height:      unknown: " << unit.error().message() << "\n";
    }
    out << "closed:      " << (edges.closed() ? "yes" : "no") << " (" << edges.boundaryEdges
        << " boundary edges, " << edges.nonManifoldEdges << " non-manifold edges)\n";
    out << "components:  " << components.count() << "\n";
    out << "attributes:  " << (mesh->hasNormals() ? "normals " : "") << (mesh->hasColours() ? "colours " : "")
        << (mesh->hasUvs() ? "uvs " : "")
        << (mesh->hasGroups() ? std::to_string(mesh->groupNames.size()) + " groups" : "") << "\n";
  }
  if (!unit && options.units != "auto") {
    err << "station info: " << unit.error().message() << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

}  // namespace

void addInfoCommand(CLI::App& app, CommandAction& action) {
  auto options = std::make_shared<InfoOptions>();
  auto* cmd = app.add_subcommand(
      "info", "print vertex and triangle counts, size, units and closedness of a mesh file");
  cmd->add_option("file", options->file, "mesh file: .obj .ply .stl .wrl .wrz .x3d")->required();
  cmd->add_option("--units", options->units, "unit of the file: auto, m, dm, cm or mm")
      ->check(CLI::IsMember({"auto", "m", "dm", "cm", "mm"}));
  cmd->add_option("--up", options->up, "up axis: auto (largest extent), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  cmd->add_flag("--json", options->json, "print one JSON object");
  cmd->callback([options, &action] {
    action = [options](std::ostream& out, std::ostream& err) { return runInfo(*options, out, err); };
  });
}

}  // namespace station
