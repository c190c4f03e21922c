#include "io/vtk.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace liquefy::io {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the .vtu writer declares byte_order=\"LittleEndian\"");

Error inconsistent(const std::string& what) {
  return {ErrorKind::internal, "VTK output: " + what};
}

/// XML attribute values: names come from code, but keep the file well-formed regardless.
std::string xml_escape(const std::string& s) {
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

template <class T>
void append_binary(std::string& out, const std::vector<T>& values) {
  // VTK inline binary: one base64 stream of [UInt64 byte count][the values' bytes].
  const std::uint64_t bytes = values.size() * sizeof(T);
  std::vector<std::uint8_t> raw(sizeof bytes + bytes);
  std::memcpy(raw.data(), &bytes, sizeof bytes);
  if (bytes > 0) std::memcpy(raw.data() + sizeof bytes, values.data(), bytes);
  out += base64_encode(raw);
}

template <class T>
void append_ascii(std::string& out, const std::vector<T>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ' ';
    if constexpr (std::is_same_v<T, std::uint8_t>) {
      out += fmt::format("{}", static_cast<int>(values[i]));
    } else {
      out += fmt::format("{}", values[i]);
    }
  }
}

template <class T>
void append_data_array(std::string& out, const char* type, const std::string& name, int components,
                       const std::vector<T>& values, VtkEncoding encoding) {
  out += fmt::format("        <DataArray type=\"{}\" Name=\"{}\"", type, xml_escape(name));
  if (components != 1) out += fmt::format(" NumberOfComponents=\"{}\"", components);
  out += fmt::format(" format=\"{}\">\n          ",
                     encoding == VtkEncoding::ascii ? "ascii" : "binary");
  if (encoding == VtkEncoding::ascii) {
    append_ascii(out, values);
  } else {
    append_binary(out, values);
  }
  out += "\n        </DataArray>\n";
}

int nodes_required(VtkCellType type) {
  switch (type) {
    case VtkCellType::vertex:
      return 1;
    case VtkCellType::line:
      return 2;
    case VtkCellType::triangle:
      return 3;
    case VtkCellType::quad:
      return 4;
    case VtkCellType::tetra:
      return 4;
    case VtkCellType::hexahedron:
      return 8;
    case VtkCellType::poly_vertex:
    case VtkCellType::poly_line:
    case VtkCellType::polygon:
      return 0;  // any number
  }
  return 0;
}

}  // namespace

std::string base64_encode(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t n =
        (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t n = std::uint32_t{bytes[i]} << 16;
    if (rest == 2) n |= std::uint32_t{bytes[i + 1]} << 8;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += rest == 2 ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void VtkUnstructuredGrid::add_cell(VtkCellType type, std::span<const std::int64_t> nodes) {
  const int required = nodes_required(type);
  if (nodes.empty() || (required > 0 && nodes.size() != static_cast<std::size_t>(required))) {
    throw inconsistent(
        fmt::format("cell type {} given {} nodes", static_cast<int>(type), nodes.size()));
  }
  connectivity_.insert(connectivity_.end(), nodes.begin(), nodes.end());
  offsets_.push_back(static_cast<std::int64_t>(connectivity_.size()));
  types_.push_back(static_cast<std::uint8_t>(type));
}

void VtkUnstructuredGrid::add_vertex_cells() {
  for (std::size_t i = 0; i < points.size(); ++i) {
    add_cell(VtkCellType::vertex, {static_cast<std::int64_t>(i)});
  }
}

void VtkUnstructuredGrid::add_point_scalar(const std::string& name, std::vector<double> values) {
  point_data_.push_back({name, 1, std::move(values)});
}

void VtkUnstructuredGrid::add_cell_scalar(const std::string& name, std::vector<double> values) {
  cell_data_.push_back({name, 1, std::move(values)});
}

namespace {

std::vector<double> flatten(const std::vector<Vec3>& values) {
  std::vector<double> out;
  out.reserve(3 * values.size());
  for (const Vec3& v : values) out.insert(out.end(), {v.x(), v.y(), v.z()});
  return out;
}

std::vector<double> flatten(const std::vector<Sym3>& values) {
  std::vector<double> out;
  out.reserve(9 * values.size());
  for (const Sym3& t : values) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) out.push_back(t(r, c));
    }
  }
  return out;
}

}  // namespace

void VtkUnstructuredGrid::add_point_vector(const std::string& name,
                                           const std::vector<Vec3>& values) {
  point_data_.push_back({name, 3, flatten(values)});
}

void VtkUnstructuredGrid::add_cell_vector(const std::string& name,
                                          const std::vector<Vec3>& values) {
  cell_data_.push_back({name, 3, flatten(values)});
}

void VtkUnstructuredGrid::add_point_tensor(const std::string& name,
                                           const std::vector<Sym3>& values) {
  point_data_.push_back({name, 9, flatten(values)});
}

void VtkUnstructuredGrid::add_cell_tensor(const std::string& name,
                                          const std::vector<Sym3>& values) {
  cell_data_.push_back({name, 9, flatten(values)});
}

std::string VtkUnstructuredGrid::to_xml(VtkEncoding encoding) const {
  const std::size_t n_points = points.size();
  const std::size_t n_cells = types_.size();
  for (const std::int64_t node : connectivity_) {
    if (node < 0 || static_cast<std::size_t>(node) >= n_points) {
      throw inconsistent(fmt::format("cell node {} outside the {} points", node, n_points));
    }
  }
  for (const Array& a : point_data_) {
    if (a.values.size() != n_points * static_cast<std::size_t>(a.components)) {
      throw inconsistent(fmt::format("point array '{}' has {} tuples for {} points", a.name,
                                     a.values.size() / static_cast<std::size_t>(a.components),
                                     n_points));
    }
  }
  for (const Array& a : cell_data_) {
    if (a.values.size() != n_cells * static_cast<std::size_t>(a.components)) {
      throw inconsistent(fmt::format("cell array '{}' has {} tuples for {} cells", a.name,
                                     a.values.size() / static_cast<std::size_t>(a.components),
                                     n_cells));
    }
  }

  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out +=
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n";
  out += "  <UnstructuredGrid>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n_points, n_cells);
  out += "      <Points>\n";
  append_data_array(out, "Float64", "Points", 3, flatten(points), encoding);
  out += "      </Points>\n";
  out += "      <Cells>\n";
  append_data_array(out, "Int64", "connectivity", 1, connectivity_, encoding);
  append_data_array(out, "Int64", "offsets", 1, offsets_, encoding);
  append_data_array(out, "UInt8", "types", 1, types_, encoding);
  out += "      </Cells>\n";
  auto section = [&](const char* tag, const std::vector<Array>& arrays) {
    if (arrays.empty()) return;
    out += fmt::format("      <{}>\n", tag);
    for (const Array& a : arrays)
      append_data_array(out, "Float64", a.name, a.components, a.values, encoding);
    out += fmt::format("      </{}>\n", tag);
  };
  section("PointData", point_data_);
  section("CellData", cell_data_);
  out += "    </Piece>\n";
  out += "  </UnstructuredGrid>\n";
  out += "</VTKFile>\n";
  return out;
}

void VtkUnstructuredGrid::write(const std::filesystem::path& path, VtkEncoding encoding) const {
  write_file_atomically(path, to_xml(encoding));
}

PvdCollection::PvdCollection(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) {}

void PvdCollection::add(double time, const std::filesystem::path& file) {
  const std::filesystem::path folder = path_.parent_path();
  std::filesystem::path stored = file;
  // Relative entries keep an output folder movable (copied, zipped, opened elsewhere).
  if (!folder.empty() || file.is_absolute()) {
    const auto base = std::filesystem::absolute(folder.empty() ? "." : folder).lexically_normal();
    const auto target = std::filesystem::absolute(file).lexically_normal();
    const auto relative = target.lexically_relative(base);
    if (!relative.empty() && *relative.begin() != "..") stored = relative;
  }
  entries_.push_back({time, stored.generic_string()});
  write_file_atomically(path_, to_xml());
}

std::string PvdCollection::to_xml() const {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const Entry& e : entries_) {
    out += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", e.time,
                       xml_escape(e.file));
  }
  out += "  </Collection>\n";
  out += "</VTKFile>\n";
  return out;
}

}  // namespace liquefy::io
