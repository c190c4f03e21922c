#pragma once
// ParaView output: VTK XML UnstructuredGrid (.vtu) and a .pvd collection for time series.
//
// DEM particles: points with point data (radius, velocity...) and one vertex cell per point
// so every ParaView representation shows them; DEM contact network: points at particle
// centres, one line cell per contact with cell data (normal force...); continuum grid: quad
// cells with point data (displacement) and cell data (stress tensor, r_u).
//
//   io::VtkUnstructuredGrid grid;
//   grid.points = centres;
//   grid.add_vertex_cells();
//   grid.add_point_scalar("radius_m", radii);
//   grid.add_point_vector("velocity_m_per_s", velocities);
//   grid.write(out / "particles_000010.vtu");
//   pvd.add(time_s, out / "particles_000010.vtu");   // rewrites particles.pvd atomically
//
// Arrays are written as base64 binary (Float64, Int64 connectivity, header UInt64), the
// layout ParaView and meshio read; ASCII is available for debugging.

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "core/sym3.hpp"

namespace liquefy::io {

/// VTK cell type ids (vtkCellType.h).
enum class VtkCellType : std::uint8_t {
  vertex = 1,
  poly_vertex = 2,
  line = 3,
  poly_line = 4,
  triangle = 5,
  polygon = 7,
  quad = 9,
  tetra = 10,
  hexahedron = 12,
};

enum class VtkEncoding { ascii, base64 };

class VtkUnstructuredGrid {
 public:
  std::vector<Vec3> points;

  /// One cell; node indices into `points` (checked when written). The node count must suit
  /// the type (2 for a line, 4 for a quad, ...; any >= 1 for poly_vertex/poly_line/polygon).
  void add_cell(VtkCellType type, std::span<const std::int64_t> nodes);
  void add_cell(VtkCellType type, std::initializer_list<std::int64_t> nodes) {
    add_cell(type, std::span<const std::int64_t>(nodes.begin(), nodes.size()));
  }
  /// One vertex cell per point (particles), for the points present now.
  void add_vertex_cells();
  std::size_t cell_count() const { return types_.size(); }

  /// Named arrays; sizes must match the points / cells when written. Tensors are stored as
  /// 9 components row-major, which ParaView shows as a tensor (eigenvalues, components).
  void add_point_scalar(const std::string& name, std::vector<double> values);
  void add_point_vector(const std::string& name, const std::vector<Vec3>& values);
  void add_point_tensor(const std::string& name, const std::vector<Sym3>& values);
  void add_cell_scalar(const std::string& name, std::vector<double> values);
  void add_cell_vector(const std::string& name, const std::vector<Vec3>& values);
  void add_cell_tensor(const std::string& name, const std::vector<Sym3>& values);

  /// The .vtu document. Internal error on inconsistent sizes or out-of-range node indices.
  std::string to_xml(VtkEncoding encoding = VtkEncoding::base64) const;
  /// Writes to_xml() atomically (creating the folder).
  void write(const std::filesystem::path& path, VtkEncoding encoding = VtkEncoding::base64) const;

 private:
  struct Array {
    std::string name;
    int components = 1;
    std::vector<double> values;  // tuples flattened
  };
  std::vector<std::int64_t> connectivity_;
  std::vector<std::int64_t> offsets_;  // end of each cell in connectivity_
  std::vector<std::uint8_t> types_;
  std::vector<Array> point_data_;
  std::vector<Array> cell_data_;
};

/// A ParaView time series: `<Collection>` of (time, file). Rewritten atomically after every
/// add, so the .pvd always lists exactly the frames that are complete on disk.
class PvdCollection {
 public:
  explicit PvdCollection(std::filesystem::path pvd_path);

  /// `file` is stored relative to the .pvd's folder when it lies below it.
  void add(double time, const std::filesystem::path& file);

  struct Entry {
    double time;
    std::string file;
  };
  const std::vector<Entry>& entries() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }
  std::string to_xml() const;

 private:
  std::filesystem::path path_;
  std::vector<Entry> entries_;
};

/// Base64 (RFC 4648, with padding) of raw bytes, as VTK's binary inline format uses.
std::string base64_encode(std::span<const std::uint8_t> bytes);

}  // namespace liquefy::io
