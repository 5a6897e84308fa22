#include "engine/io/xdmf.hpp"

#include <cstdio>
#include <map>
#include <sstream>

namespace scree::io {
namespace {

// XML text: the file name is the user's.
std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string dims_text(const std::vector<std::size_t>& dims) {
  std::string s;
  for (std::size_t d : dims) s += (s.empty() ? "" : " ") + std::to_string(d);
  return s;
}

// <DataItem> of one HDF5 dataset, by reference.
void data_item(std::ostream& o, const CatalogDataset& d, const std::string& h5, const char* indent) {
  const char* type = d.kind == 'f' ? "Float" : "Int";
  const int precision = d.kind == 'i' ? 4 : 8;
  o << indent << "<DataItem Dimensions=\"" << dims_text(d.dims) << "\" NumberType=\"" << type << "\" Precision=\"" << precision
    << "\" Format=\"HDF\">" << h5 << ":" << d.path << "</DataItem>\n";
}

// The datasets directly inside one group of a frame, by name.
using Members = std::map<std::string, const CatalogDataset*>;

// An <Attribute> per dataset of `m` with `rows` rows (other than `skip`), named without `prefix`.
void attributes(std::ostream& o, const Members& m, std::size_t rows, const std::string& prefix, const std::vector<std::string>& skip,
                const char* center, const std::string& h5) {
  for (const auto& [name, d] : m) {
    bool skipped = false;
    for (const auto& s : skip) skipped = skipped || s == name;
    if (skipped || name.compare(0, prefix.size(), prefix) != 0 || d->dims.empty() || d->dims[0] != rows) continue;
    const char* type = d->dims.size() == 1 ? "Scalar" : (d->dims.size() == 2 && d->dims[1] == 3 ? "Vector" : "Matrix");
    o << "      <Attribute Name=\"" << name.substr(prefix.size()) << "\" AttributeType=\"" << type << "\" Center=\"" << center << "\">\n";
    data_item(o, *d, h5, "        ");
    o << "      </Attribute>\n";
  }
}

const CatalogDataset* find(const Members& m, const std::string& name) {
  auto it = m.find(name);
  return it == m.end() ? nullptr : it->second;
}

// A cloud of points (Polyvertex) at `pos`, with the group's other row-matched datasets as attributes.
void points_grid(std::ostream& o, const std::string& name, const Members& m, const std::string& prefix, const std::string& h5) {
  const CatalogDataset* pos = find(m, prefix + "pos");
  if (!pos || pos->dims.size() != 2 || pos->dims[0] == 0) return;
  const std::size_t n = pos->dims[0];
  o << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
    << "      <Geometry GeometryType=\"XYZ\">\n";
  data_item(o, *pos, h5, "        ");
  o << "      </Geometry>\n";
  attributes(o, m, n, prefix, {prefix + "pos"}, "Node", h5);
  o << "    </Grid>\n";
}

// Cells of `nodes` corners (Triangle or Polyline) over `points`.
void cells_grid(std::ostream& o, const std::string& name, const CatalogDataset* points, const CatalogDataset* cells, const char* topology, int nodes,
                const Members* cell_attrs, const std::string& prefix, const std::vector<std::string>& skip, const std::string& h5) {
  if (!points || !cells || cells->dims.size() != 2 || cells->dims[0] == 0 || points->dims.empty() || points->dims[0] == 0) return;
  o << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << "      <Topology TopologyType=\"" << topology << "\" NumberOfElements=\"" << cells->dims[0] << "\" NodesPerElement=\"" << nodes << "\">\n";
  data_item(o, *cells, h5, "        ");
  o << "      </Topology>\n      <Geometry GeometryType=\"XYZ\">\n";
  data_item(o, *points, h5, "        ");
  o << "      </Geometry>\n";
  if (cell_attrs) attributes(o, *cell_attrs, cells->dims[0], prefix, skip, "Cell", h5);
  o << "    </Grid>\n";
}

}  // namespace

std::string xdmf_text(const std::vector<CatalogFrame>& frames, const std::string& h5_name) {
  const std::string h5 = escape(h5_name);
  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<!-- Scree run " << h5
    << ": open this file in ParaView (Xdmf Reader); layout in docs/hdf5.md -->\n"
    << "<Xdmf Version=\"2.0\">\n<Domain>\n<Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const CatalogFrame& f = frames[k];
    // the datasets of each group of the frame: "frames", "walls", "bodies", "walls/mesh_3", ...
    const std::string key = "/" + std::to_string(k) + "/";
    std::map<std::string, Members> groups;
    for (const CatalogDataset& d : f.datasets) {
      const auto at = d.path.find(key);
      if (d.path.empty() || at == std::string::npos) continue;
      const std::string root = d.path.substr(1, at - 1), rest = d.path.substr(at + key.size());
      const auto slash = rest.rfind('/');
      const std::string group = slash == std::string::npos ? root : root + "/" + rest.substr(0, slash);
      groups[group][slash == std::string::npos ? rest : rest.substr(slash + 1)] = &d;
    }
    char time[40];
    std::snprintf(time, sizeof time, "%.17g", f.time);
    o << "  <Grid Name=\"frame " << k << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "    <Time Value=\"" << time << "\"/>\n";
    if (auto it = groups.find("frames"); it != groups.end()) points_grid(o, "balls", it->second, "", h5);
    if (auto it = groups.find("walls"); it != groups.end())
      cells_grid(o, "planes", find(it->second, "plane_points"), find(it->second, "plane_triangles"), "Triangle", 3, nullptr, "", {}, h5);
    for (const auto& [g, m] : groups)
      if (g.compare(0, 6, "walls/") == 0) cells_grid(o, g.substr(6), find(m, "points"), find(m, "triangles"), "Triangle", 3, nullptr, "", {}, h5);
    if (auto it = groups.find("bodies"); it != groups.end()) {
      points_grid(o, "bodies", it->second, "body_", h5);
      points_grid(o, "clumps", it->second, "clump_", h5);
      cells_grid(o, "cables", find(it->second, "cable_points"), find(it->second, "cable_lines"), "Polyline", 2, &it->second, "cable_",
                 {"cable_points", "cable_lines"}, h5);
    }
    o << "  </Grid>\n";
  }
  o << "</Grid>\n</Domain>\n</Xdmf>\n";
  return o.str();
}

}  // namespace scree::io
