#include "dem/sample.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace liquefy::dem {

double sample_radius(double r_min, double r_max, double u) {
  const double ratio = r_min / r_max;
  return r_min / std::sqrt(1.0 - u * (1.0 - ratio * ratio));
}

void generate_lattice(Simulation& sim, const LatticeSpec& spec, Rng& rng) {
  const double spacing = spec.spacing_factor * spec.r_max;
  for (int k = 0; k < spec.nz; ++k)
    for (int j = 0; j < spec.ny; ++j)
      for (int i = 0; i < spec.nx; ++i) {
        const double r = sample_radius(spec.r_min, spec.r_max, rng.uniform());
        const double cos_theta = 2.0 * rng.uniform() - 1.0;
        const double phi = 2.0 * M_PI * rng.uniform();
        const double speed = spec.max_speed * rng.uniform();
        const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
        const V3 v{speed * sin_theta * std::cos(phi), speed * sin_theta * std::sin(phi), speed * cos_theta};
        sim.particles.add({(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing}, r, spec.density, v);
      }
  sim.set_box({0, 0, 0}, {spec.nx * spacing, spec.ny * spacing, spec.nz * spacing});
}

std::vector<ParticleRecord> read_particle_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw input_error("cannot open the particle file", {.file = path.string(), .allowed = "an existing file with lines 'x y z radius [vx vy vz]'"});
  std::vector<ParticleRecord> out;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::vector<double> values;
    std::string word;
    while (fields >> word) {
      try {
        std::size_t used = 0;
        values.push_back(std::stod(word, &used));
        if (used != word.size()) throw std::invalid_argument(word);
      } catch (const std::exception&) {
        throw input_error("not a number in the particle file",
                          {.file = path.string(), .line = line_number, .value = word, .allowed = "x y z radius [vx vy vz] in SI units"});
      }
    }
    if (values.empty()) continue;
    if (values.size() != 4 && values.size() != 7)
      throw input_error(fmt::format("expected 4 or 7 numbers, found {}", values.size()),
                        {.file = path.string(), .line = line_number, .value = line, .allowed = "x y z radius [vx vy vz]"});
    if (!(values[3] > 0.0) || !std::isfinite(values[3]))
      throw input_error("particle radius must be positive",
                        {.file = path.string(), .line = line_number, .value = fmt::format("{}", values[3]), .allowed = "> 0 (metres)"});
    ParticleRecord rec{values[0], values[1], values[2], values[3]};
    if (values.size() == 7) {
      rec.vx = values[4];
      rec.vy = values[5];
      rec.vz = values[6];
    }
    out.push_back(rec);
  }
  if (out.empty()) throw input_error("the particle file holds no particles", {.file = path.string()});
  return out;
}

void write_particle_file(const std::filesystem::path& path, const Simulation& sim) {
  std::ofstream out(path);
  out << "# x y z radius vx vy vz (SI)\n";
  const Particles& p = sim.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    out << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.position[i].x,
                       p.position[i].y, p.position[i].z, p.radius[i], p.velocity[i].x, p.velocity[i].y,
                       p.velocity[i].z);
  if (!out) throw Error(ErrorKind::io, "cannot write the particle file", {.file = path.string()});
}

void validate_initial_state(const Simulation& sim, double allowed_overlap, const std::string& source) {
  const Particles& p = sim.particles;
  if (p.size() == 0) throw input_error("no particles", {.file = source});
  const double r_max = *std::max_element(p.radius.begin(), p.radius.end());
  for (int axis = 0; axis < 3; ++axis) {
    const double length = sim.box_length(axis);
    if (!(length > 2.0 * r_max))
      throw input_error(fmt::format("the wall box is smaller than the largest particle along {}", "xyz"[axis]),
                        {.file = source, .key = fmt::format("box length {}", "xyz"[axis]),
                         .value = fmt::format("{:.6g} m", length),
                         .allowed = fmt::format("> largest diameter {:.6g} m", 2.0 * r_max)});
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int axis = 0; axis < 3; ++axis) {
      const double x = p.position[i][axis];
      if (!(x > sim.walls[2 * axis].position && x < sim.walls[2 * axis + 1].position))
        throw input_error(fmt::format("particle {} lies outside the wall box", i),
                          {.file = source, .value = fmt::format("{} = {:.6g} m", "xyz"[axis], x),
                           .allowed = fmt::format("[{:.6g}, {:.6g}] m", sim.walls[2 * axis].position,
                                                  sim.walls[2 * axis + 1].position)});
    }
  // Overlaps: a throw-away engine builds the pair list (cells) without moving anything.
  Simulation probe(sim.contact_params(), {.dt = sim.dt(), .skin = 0.0, .threads = 1});
  probe.particles = sim.particles;
  probe.walls = sim.walls;
  probe.rebuild_pairs();
  const auto& pairs = probe.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::uint32_t a = pairs.i[k], b = pairs.j[k];
    const double overlap = p.radius[a] + p.radius[b] - norm(p.position[a] - p.position[b]);
    const double limit = allowed_overlap * std::min(p.radius[a], p.radius[b]);
    if (overlap > limit)
      throw input_error(fmt::format("particles {} and {} overlap initially", a, b),
                        {.file = source, .value = fmt::format("overlap {:.6g} m", overlap),
                         .allowed = fmt::format("<= {:.6g} m (allowed_overlap = {} x smaller radius)", limit, allowed_overlap)});
  }
}

}  // namespace liquefy::dem
