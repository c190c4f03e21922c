#include "io/vtk.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "core/error.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::Sym3;
using liquefy::Vec3;
using liquefy::io::PvdCollection;
using liquefy::io::VtkCellType;
using liquefy::io::VtkEncoding;
using liquefy::io::VtkUnstructuredGrid;

// A minimal XML reader: enough to prove the file is well-formed (every tag closed in order,
// attributes quoted) and to get at attributes and element text.
struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;
  std::vector<std::unique_ptr<Element>> children;

  std::vector<const Element*> all(const std::string& tag) const {
    std::vector<const Element*> out;
    for (const auto& c : children) {
      if (c->name == tag) out.push_back(c.get());
      auto below = c->all(tag);
      out.insert(out.end(), below.begin(), below.end());
    }
    return out;
  }
  const Element* data_array(const std::string& array_name) const {
    for (const Element* e : all("DataArray")) {
      if (e->attributes.at("Name") == array_name) return e;
    }
    return nullptr;
  }
};

std::unique_ptr<Element> parse_xml(const std::string& xml) {
  auto root = std::make_unique<Element>();
  std::vector<Element*> stack{root.get()};
  std::size_t i = 0;
  while (i < xml.size()) {
    if (xml[i] != '<') {
      const std::size_t next = xml.find('<', i);
      stack.back()->text += xml.substr(i, next - i);
      i = next == std::string::npos ? xml.size() : next;
      continue;
    }
    const std::size_t close = xml.find('>', i);
    if (close == std::string::npos) throw std::runtime_error("unterminated tag");
    std::string tag = xml.substr(i + 1, close - i - 1);
    i = close + 1;
    if (tag.starts_with("?")) continue;  // declaration
    if (tag.starts_with("/")) {
      if (stack.size() < 2 || stack.back()->name != tag.substr(1)) {
        throw std::runtime_error("mismatched closing tag " + tag);
      }
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.ends_with("/");
    if (self_closing) tag.pop_back();
    auto e = std::make_unique<Element>();
    std::istringstream in(tag);
    in >> e->name;
    std::string rest;
    std::getline(in, rest);
    std::size_t p = 0;
    while ((p = rest.find('=', p)) != std::string::npos) {
      std::size_t k = p;
      while (k > 0 && rest[k - 1] != ' ') --k;
      const std::string key = rest.substr(k, p - k);
      if (rest[p + 1] != '"') throw std::runtime_error("unquoted attribute " + key);
      const std::size_t end = rest.find('"', p + 2);
      e->attributes[key] = rest.substr(p + 2, end - p - 2);
      p = end;
    }
    Element* raw = e.get();
    stack.back()->children.push_back(std::move(e));
    if (!self_closing) stack.push_back(raw);
  }
  if (stack.size() != 1) throw std::runtime_error("unclosed element " + stack.back()->name);
  return root;
}

std::vector<std::uint8_t> base64_decode(const std::string& text) {
  static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (char c : text) {
    const auto v = alphabet.find(c);
    if (v == std::string::npos) continue;  // padding, whitespace
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

/// Values of a binary DataArray, checking its UInt64 byte-count header.
template <class T>
std::vector<T> binary_values(const Element& array) {
  const auto bytes = base64_decode(array.text);
  std::uint64_t count = 0;
  EXPECT_GE(bytes.size(), sizeof count);
  std::memcpy(&count, bytes.data(), sizeof count);
  EXPECT_EQ(count, bytes.size() - sizeof count);
  std::vector<T> values(count / sizeof(T));
  std::memcpy(values.data(), bytes.data() + sizeof count, count);
  return values;
}

std::vector<double> ascii_values(const Element& array) {
  std::istringstream in(array.text);
  std::vector<double> out;
  double v = 0;
  while (in >> v) out.push_back(v);
  return out;
}

/// Three particles and two contacts, the way the DEM writes a frame.
VtkUnstructuredGrid particles_and_contacts() {
  VtkUnstructuredGrid grid;
  grid.points = {Vec3(0, 0, 0), Vec3(1e-3, 0, 0), Vec3(0, 2e-3, 0.5e-3)};
  grid.add_vertex_cells();
  grid.add_cell(VtkCellType::line, {0, 1});
  grid.add_cell(VtkCellType::line, {0, 2});
  grid.add_point_scalar("radius_m", {5e-4, 5e-4, 7e-4});
  grid.add_point_vector("velocity_m_per_s", {Vec3(1, 2, 3), Vec3(0, 0, 0), Vec3(-1, 0.5, 0)});
  grid.add_cell_scalar("normal_force_n", {0, 0, 0, 1.5, 2.5});
  return grid;
}

TEST(Vtk, Base64MatchesRfc4648Vectors) {
  auto enc = [](const std::string& s) {
    return liquefy::io::base64_encode(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
}

TEST(Vtk, BinaryVtuIsWellFormedWithRightCountsAndValues) {
  const auto root = parse_xml(particles_and_contacts().to_xml(VtkEncoding::base64));
  const auto pieces = root->all("Piece");
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0]->attributes.at("NumberOfPoints"), "3");
  EXPECT_EQ(pieces[0]->attributes.at("NumberOfCells"), "5");
  const auto points = binary_values<double>(*root->data_array("Points"));
  ASSERT_EQ(points.size(), 9u);
  EXPECT_EQ(points[7], 2e-3);
  EXPECT_EQ(binary_values<std::int64_t>(*root->data_array("connectivity")),
            (std::vector<std::int64_t>{0, 1, 2, 0, 1, 0, 2}));
  EXPECT_EQ(binary_values<std::int64_t>(*root->data_array("offsets")),
            (std::vector<std::int64_t>{1, 2, 3, 5, 7}));
  EXPECT_EQ(binary_values<std::uint8_t>(*root->data_array("types")),
            (std::vector<std::uint8_t>{1, 1, 1, 3, 3}));
  const Element* velocity = root->data_array("velocity_m_per_s");
  EXPECT_EQ(velocity->attributes.at("NumberOfComponents"), "3");
  EXPECT_EQ(binary_values<double>(*velocity)[6], -1.0);
  EXPECT_EQ(binary_values<double>(*root->data_array("normal_force_n"))[4], 2.5);
  EXPECT_EQ(root->all("PointData").size(), 1u);
  EXPECT_EQ(root->all("CellData").size(), 1u);
}

TEST(Vtk, AsciiQuadGridWithTensorCellData) {
  // 2 x 1 quads of a continuum grid: 6 nodes, 2 zones, a stress tensor per zone.
  VtkUnstructuredGrid grid;
  for (int j = 0; j <= 1; ++j) {
    for (int i = 0; i <= 2; ++i) grid.points.emplace_back(i, j, 0);
  }
  grid.add_cell(VtkCellType::quad, {0, 1, 4, 3});
  grid.add_cell(VtkCellType::quad, {1, 2, 5, 4});
  Sym3 s;
  s << 1, 4, 0, 4, 2, 5, 0, 5, 3;
  grid.add_cell_tensor("stress_pa", {s, 2 * s});
  grid.add_point_vector("displacement_m", std::vector<Vec3>(6, Vec3(0.1, 0, 0)));
  const auto root = parse_xml(grid.to_xml(VtkEncoding::ascii));
  EXPECT_EQ(root->all("Piece")[0]->attributes.at("NumberOfCells"), "2");
  const Element* stress = root->data_array("stress_pa");
  EXPECT_EQ(stress->attributes.at("NumberOfComponents"), "9");
  EXPECT_EQ(stress->attributes.at("format"), "ascii");
  const auto values = ascii_values(*stress);
  ASSERT_EQ(values.size(), 18u);
  EXPECT_EQ(values[1], 4.0);    // xy
  EXPECT_EQ(values[14], 10.0);  // 2 * yz of the second zone
  EXPECT_EQ(ascii_values(*root->data_array("types")), (std::vector<double>{9, 9}));
  EXPECT_EQ(ascii_values(*root->data_array("displacement_m")).size(), 18u);
}

TEST(Vtk, InconsistentSizesAreInternalErrors) {
  VtkUnstructuredGrid grid = particles_and_contacts();
  grid.add_point_scalar("short", {1.0});
  EXPECT_THROW(grid.to_xml(), liquefy::Error);
  VtkUnstructuredGrid bad_node;
  bad_node.points = {Vec3::Zero()};
  bad_node.add_cell(VtkCellType::line, {0, 3});
  EXPECT_THROW(bad_node.to_xml(), liquefy::Error);
  EXPECT_THROW(bad_node.add_cell(VtkCellType::quad, {0, 1, 2}), liquefy::Error);
}

TEST(Vtk, PvdListsFramesRelativeAndIsRewrittenEachAdd) {
  const fs::path dir = fs::temp_directory_path() / ("liquefy_io_pvd_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  PvdCollection pvd(dir / "particles.pvd");
  const VtkUnstructuredGrid grid = particles_and_contacts();
  grid.write(dir / "frames" / "p_0.vtu");
  pvd.add(0.0, dir / "frames" / "p_0.vtu");
  auto read = [&] {
    std::ifstream in(dir / "particles.pvd");
    std::ostringstream s;
    s << in.rdbuf();
    return parse_xml(s.str());
  };
  EXPECT_EQ(read()->all("DataSet").size(), 1u);
  grid.write(dir / "frames" / "p_1.vtu");
  pvd.add(0.25, dir / "frames" / "p_1.vtu");
  const auto root = read();
  const auto sets = root->all("DataSet");
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[1]->attributes.at("file"), "frames/p_1.vtu");
  EXPECT_EQ(sets[1]->attributes.at("timestep"), "0.25");
  EXPECT_EQ(root->all("VTKFile")[0]->attributes.at("type"), "Collection");
  fs::remove_all(dir);
}

// VTK itself (Debian's python3-vtk9, which scripts/setup installs) reads what we wrote: the
// .vtu files with the XML reader ParaView uses, and the .pvd collection with ParaView's own
// reader when ParaView's modules are present, otherwise by VTK's XML reader on each data set
// the collection names (the time values and files as ParaView would see them).
TEST(Vtk, VtkReaderAcceptsOurFiles) {
  // The distribution's Python carries the VTK modules even when another python3 is first on
  // PATH (pyenv); pvpython always does but starts slowly.
  std::string python;
  for (const char* candidate : {"/usr/bin/python3", "python3", "pvpython"}) {
    const std::string probe =
        std::string(candidate) + " -c 'import vtkmodules.vtkIOXML' >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) {
      python = candidate;
      break;
    }
  }
  if (python.empty()) GTEST_SKIP() << "vtkmodules (python3-vtk9) not installed";
  const fs::path dir =
      fs::temp_directory_path() / ("liquefy_io_vtkread_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  particles_and_contacts().write(dir / "binary.vtu", VtkEncoding::base64);
  particles_and_contacts().write(dir / "ascii.vtu", VtkEncoding::ascii);
  PvdCollection pvd(dir / "series.pvd");
  pvd.add(0.0, dir / "binary.vtu");
  pvd.add(1.0, dir / "ascii.vtu");
  std::ofstream(dir / "read.py") << R"(import sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
for name in ("binary.vtu", "ascii.vtu"):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(sys.argv[1] + "/" + name)
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() == 3, g.GetNumberOfPoints()
    assert g.GetNumberOfCells() == 5, g.GetNumberOfCells()
    assert g.GetCellType(4) == 3
    v = g.GetPointData().GetArray("velocity_m_per_s")
    assert v.GetNumberOfComponents() == 3 and v.GetTuple3(2) == (-1.0, 0.5, 0.0), v.GetTuple3(2)
    f = g.GetCellData().GetArray("normal_force_n")
    assert f.GetValue(4) == 2.5
try:
    from paraview.modules.vtkPVVTKExtensionsIOCore import vtkPVDReader  # what ParaView opens .pvd with
except ImportError:
    vtkPVDReader = None
if vtkPVDReader is not None:
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as pipeline
    c = vtkPVDReader()
    c.SetFileName(sys.argv[1] + "/series.pvd")
    c.UpdateInformation()
    steps = c.GetOutputInformation(0).Get(pipeline.TIME_STEPS())
    assert tuple(steps) == (0.0, 1.0), steps
    c.Update()
    assert c.GetOutputDataObject(0).GetNumberOfPoints() == 3
else:
    import os, xml.etree.ElementTree as ET
    root = ET.parse(sys.argv[1] + "/series.pvd").getroot()
    assert root.get("type") == "Collection", root.get("type")
    sets = root.find("Collection").findall("DataSet")
    assert [float(d.get("timestep")) for d in sets] == [0.0, 1.0], [d.get("timestep") for d in sets]
    for d in sets:
        r = vtkXMLUnstructuredGridReader()
        r.SetFileName(os.path.join(sys.argv[1], d.get("file")))
        r.Update()
        assert r.GetOutput().GetNumberOfPoints() == 3, d.get("file")
print("ok")
)";
  const std::string command =
      python + " " + (dir / "read.py").string() + " " + dir.string() + " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("ok"), std::string::npos) << output;
  fs::remove_all(dir);
}

}  // namespace
