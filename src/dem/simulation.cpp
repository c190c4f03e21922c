#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"

namespace liquefy::dem {

namespace {
constexpr std::size_t wall_chunk = 512;  // fixed so the wall-force sum order never changes

// Below this many particles per thread, fork/join costs more than the work it shares.
constexpr std::size_t particles_per_thread = 1000;
// An explicit request is honoured (tests compare thread counts on small samples).
int threads_for(int requested, std::size_t particles) {
  if (requested > 0) return requested;
  const int cap = static_cast<int>(std::max<std::size_t>(1, particles / particles_per_thread));
  return std::min(omp_get_max_threads(), cap);
}
}  // namespace

std::uint32_t Particles::add(const V3& x, double r, double density, const V3& v, const V3& w) {
  const double m = density * 4.0 / 3.0 * M_PI * r * r * r;
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  force.push_back({});
  torque.push_back({});
  radius.push_back(r);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  return static_cast<std::uint32_t>(radius.size() - 1);
}

Simulation::Simulation(const ContactParams& contact, const EngineOptions& options)
    : contact_params_(contact), law_(ContactLaw::from(contact)), options_(options) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      walls[2 * axis + side].axis = axis;
      walls[2 * axis + side].side = side;
    }
}

void Simulation::set_box(const V3& lo, const V3& hi) {
  for (int axis = 0; axis < 3; ++axis) {
    walls[2 * axis].position = lo[axis];
    walls[2 * axis + 1].position = hi[axis];
    walls[2 * axis].velocity = walls[2 * axis + 1].velocity = 0.0;
  }
}

double Simulation::wall_area(int axis) const {
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  return box_length(a) * box_length(b);
}

void Simulation::set_contact(const ContactParams& contact) {
  contact_params_ = contact;
  law_ = ContactLaw::from(contact);
  update_pair_constants();
}

void Simulation::update_pair_constants() {
  const std::size_t m = pairs_.size();
  pair_constants_.resize(m);
  const Particles& P = particles;
  for (std::size_t p = 0; p < m; ++p) {
    const std::uint32_t a = pairs_.i[p], b = pairs_.j[p];
    pair_constants_[p] =
        pair_constants(law_.normal, P.radius[a], P.radius[b], P.inv_mass[a], P.inv_mass[b]);
  }
}

void Simulation::initialize() {
  rebuild_pairs();
  compute_forces();
}

std::size_t Simulation::contact_count() const {
  std::size_t n = 0;
  for (const std::uint8_t s : pairs_.state) n += (s & touching_bit) ? 1 : 0;
  return n;
}

const ContactHistory* Simulation::find_history(std::uint32_t a, std::uint32_t b) const {
  const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
  if (lo + 1 >= as_i_offset_.size()) return nullptr;
  const auto begin = pairs_.j.begin() + as_i_offset_[lo];
  const auto end = pairs_.j.begin() + as_i_offset_[lo + 1];
  const auto it = std::lower_bound(begin, end, hi);
  if (it == end || *it != hi) return nullptr;
  return &pairs_.history[static_cast<std::size_t>(it - pairs_.j.begin())];
}

void Simulation::rebuild_pairs() {
  const std::size_t n = particles.size();
  const auto& x = particles.position;
  const auto& r = particles.radius;
  ++rebuilds;
  Pairs fresh;
  as_i_offset_.assign(n + 1, 0);
  if (n > 0) {
    V3 lo = x[0], hi = x[0];
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      lo = {std::min(lo.x, x[i].x), std::min(lo.y, x[i].y), std::min(lo.z, x[i].z)};
      hi = {std::max(hi.x, x[i].x), std::max(hi.y, x[i].y), std::max(hi.z, x[i].z)};
      r_max = std::max(r_max, r[i]);
    }
    const double cell = 2.0 * r_max + options_.skin;
    std::array<long, 3> dims{};
    for (int a = 0; a < 3; ++a)
      dims[a] = std::clamp(static_cast<long>((hi[a] - lo[a]) / cell) + 1, 1L, 1L << 20);
    // Keep the grid bounded in memory even for a sparse gas of particles.
    while (dims[0] * dims[1] * dims[2] > static_cast<long>(8 * n + 64))
      for (long& d : dims) d = std::max(1L, d / 2);
    std::array<double, 3> inv{};
    for (int a = 0; a < 3; ++a)
      inv[a] = static_cast<double>(dims[a]) / std::max(hi[a] - lo[a], 1e-300) * 0.999999;
    auto coord = [&](std::size_t i, int a) {
      return std::clamp(static_cast<long>((x[i][a] - lo[a]) * inv[a]), 0L, dims[a] - 1);
    };
    const std::size_t cells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
    std::vector<std::uint32_t> cell_of(n), cell_start(cells + 1, 0), sorted(n);
    for (std::size_t i = 0; i < n; ++i) {
      cell_of[i] =
          static_cast<std::uint32_t>((coord(i, 2) * dims[1] + coord(i, 1)) * dims[0] + coord(i, 0));
      ++cell_start[cell_of[i] + 1];
    }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    {
      std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }
    const double skin = options_.skin;
    // Two passes over particles (count, then fill) so the list is built in parallel and
    // still comes out in (i, j) order whatever the thread count.
    auto visit = [&](std::size_t i, auto&& emit) {
      const long cx = coord(i, 0), cy = coord(i, 1), cz = coord(i, 2);
      for (long dz = -1; dz <= 1; ++dz) {
        const long z = cz + dz;
        if (z < 0 || z >= dims[2]) continue;
        for (long dy = -1; dy <= 1; ++dy) {
          const long y = cy + dy;
          if (y < 0 || y >= dims[1]) continue;
          for (long dx = -1; dx <= 1; ++dx) {
            const long xx = cx + dx;
            if (xx < 0 || xx >= dims[0]) continue;
            const std::size_t c = static_cast<std::size_t>((z * dims[1] + y) * dims[0] + xx);
            for (std::uint32_t s = cell_start[c]; s < cell_start[c + 1]; ++s) {
              const std::uint32_t jj = sorted[s];
              if (jj <= i) continue;
              const V3 d = x[i] - x[jj];
              const double cut = r[i] + r[jj] + skin;
              if (dot(d, d) < cut * cut) emit(jj);
            }
          }
        }
      }
    };
    const int threads = threads_for(options_.threads, particles.size());
    std::vector<std::uint32_t> count(n + 1, 0);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t c = 0;
      visit(i, [&](std::uint32_t) { ++c; });
      count[i + 1] = c;
    }
    std::partial_sum(count.begin(), count.end(), count.begin());
    fresh.i.resize(count[n]);
    fresh.j.resize(count[n]);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t k = count[i];
      visit(i, [&](std::uint32_t jj) {
        fresh.i[k] = static_cast<std::uint32_t>(i);
        fresh.j[k++] = jj;
      });
      std::sort(fresh.j.begin() + count[i], fresh.j.begin() + count[i + 1]);
    }
    as_i_offset_ = std::move(count);
  }
  // Carry histories over: both lists are sorted by (i, j).
  const std::size_t m = fresh.i.size();
  fresh.history.assign(m, ContactHistory{});
  fresh.state.assign(m, 0);
  {
    std::size_t k = 0;
    const std::size_t old_m = pairs_.size();
    for (std::size_t p = 0; p < m && k < old_m; ++p) {
      const std::uint64_t key = (std::uint64_t{fresh.i[p]} << 32) | fresh.j[p];
      while (k < old_m && ((std::uint64_t{pairs_.i[k]} << 32) | pairs_.j[k]) < key) ++k;
      if (k < old_m && pairs_.i[k] == fresh.i[p] && pairs_.j[k] == fresh.j[p]) {
        fresh.history[p] = pairs_.history[k];
        fresh.state[p] = pairs_.state[k];
      }
    }
  }
  fresh.force_i.assign(m, V3{});
  fresh.torque_i.assign(m, V3{});
  fresh.torque_j.assign(m, V3{});
  fresh.normal_force.assign(m, 0.0);
  pairs_ = std::move(fresh);
  reference_ = particles.position;
  rebuild_gather_index();
}

void Simulation::rebuild_gather_index() {
  const std::size_t n = particles.size();
  const std::size_t m = pairs_.size();
  as_i_offset_.assign(n + 1, 0);
  as_j_offset_.assign(n + 1, 0);
  for (std::size_t p = 0; p < m; ++p) {
    ++as_i_offset_[pairs_.i[p] + 1];
    ++as_j_offset_[pairs_.j[p] + 1];
  }
  std::partial_sum(as_i_offset_.begin(), as_i_offset_.end(), as_i_offset_.begin());
  std::partial_sum(as_j_offset_.begin(), as_j_offset_.end(), as_j_offset_.begin());
  as_j_pair_.resize(m);
  std::vector<std::uint32_t> fill(as_j_offset_.begin(), as_j_offset_.end() - 1);
  for (std::size_t p = 0; p < m; ++p)
    as_j_pair_[fill[pairs_.j[p]]++] = static_cast<std::uint32_t>(p);
  if (pairs_.force_i.size() != m) {
    pairs_.force_i.assign(m, V3{});
    pairs_.torque_i.assign(m, V3{});
    pairs_.torque_j.assign(m, V3{});
    pairs_.normal_force.assign(m, 0.0);
  }
  if (pairs_.state.size() != m) pairs_.state.assign(m, 0);
  update_pair_constants();
}

void Simulation::compute_forces() {
  pair_forces();
  gather_forces(false);
}

void Simulation::set_pair_kernel(PairKernel kernel) {
  if (!pair_kernel_supported(kernel))
    throw input_error(std::string("this CPU cannot run the ") + pair_kernel_name(kernel) +
                      " contact kernel");
  pair_kernel_ = resolve_pair_kernel(kernel);
}

void Simulation::pair_forces() {
  const std::size_t m = pairs_.size();
  const double dt = options_.dt;
  const ContactLaw law = law_;
  const Particles& P = particles;
  Pairs& Q = pairs_;
  const PairKernel kernel = pair_kernel_;
  const PairKernelData data{P.position.data(),      P.velocity.data(), P.angular_velocity.data(),
                            P.radius.data(),        Q.i.data(),        Q.j.data(),
                            pair_constants_.data(), Q.history.data(),  Q.force_i.data(),
                            Q.torque_i.data(),      Q.torque_j.data(), Q.normal_force.data(),
                            Q.state.data()};
  touching_.resize(m);
  std::uint32_t* touching = touching_.data();
  const int threads = threads_for(options_.threads, particles.size());
#pragma omp parallel num_threads(threads)
  {
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t begin = m * me / team, end = m * (me + 1) / team;
    evaluate_pairs(kernel, law, dt, data, begin, end, touching + begin, m, P.size());
  }
}

void Simulation::gather_forces(bool half_kick) {
  const std::size_t n = particles.size();
  const std::size_t chunks = (n + wall_chunk - 1) / wall_chunk;
  chunk_wall_force_.assign(chunks, {});
  chunk_wall_contacts_.assign(chunks, {});
  std::array<double, 6> wall_pos{}, wall_vel{};
  for (int w = 0; w < 6; ++w) {
    wall_pos[w] = walls[w].position;
    wall_vel[w] = walls[w].velocity;
  }
  const NormalLaw normal = law_.normal;
  const double half = 0.5 * options_.dt;
  Particles& P = particles;
  const Pairs& Q = pairs_;
  const PairSums sums{Q.force_i.data(),    Q.torque_i.data(),   Q.torque_j.data(), Q.state.data(),
                      as_i_offset_.data(), as_j_offset_.data(), as_j_pair_.data()};
  const int threads = threads_for(options_.threads, particles.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    std::array<double, 6> wall_force{};
    std::array<int, 6> wall_contacts{};
    const std::size_t end = std::min(n, (c + 1) * wall_chunk);
    sum_pair_forces(pair_kernel_, sums, c * wall_chunk, end, P.force.data(), P.torque.data());
    for (std::size_t i = c * wall_chunk; i < end; ++i) {
      V3 f = P.force[i], t = P.torque[i];  // the pair sums, walls added below
      const double ri = P.radius[i];
      for (int axis = 0; axis < 3; ++axis) {
        const double xa = P.position[i][axis];
        const double va = P.velocity[i][axis];
        const double lo_gap = xa - wall_pos[2 * axis];
        if (lo_gap < ri) {
          const double fw =
              wall_normal_force(normal, ri - lo_gap, va - wall_vel[2 * axis], P.mass(i));
          (axis == 0 ? f.x : axis == 1 ? f.y : f.z) += fw;
          wall_force[2 * axis] += fw;
          ++wall_contacts[2 * axis];
        }
        const double hi_gap = wall_pos[2 * axis + 1] - xa;
        if (hi_gap < ri) {
          const double fw =
              wall_normal_force(normal, ri - hi_gap, wall_vel[2 * axis + 1] - va, P.mass(i));
          (axis == 0 ? f.x : axis == 1 ? f.y : f.z) -= fw;
          wall_force[2 * axis + 1] += fw;
          ++wall_contacts[2 * axis + 1];
        }
      }
      P.force[i] = f;
      P.torque[i] = t;
      // The step's second half kick, while the particle is in cache (one pass less).
      if (half_kick) {
        P.velocity[i] += (half * P.inv_mass[i]) * f;
        P.angular_velocity[i] += (half * P.inv_inertia[i]) * t;
      }
    }
    chunk_wall_force_[c] = wall_force;
    chunk_wall_contacts_[c] = wall_contacts;
  }
  for (int w = 0; w < 6; ++w) {
    double sum = 0.0;
    int count = 0;
    for (std::size_t c = 0; c < chunks; ++c) {
      sum += chunk_wall_force_[c][w];
      count += chunk_wall_contacts_[c][w];
    }
    walls[w].force = sum;
    walls[w].contacts = count;
  }
}

void Simulation::move_walls() {
  for (Wall& w : walls) w.position += w.velocity * options_.dt;
}

void Simulation::update_servos() {
  for (Wall& w : walls) {
    if (w.control != WallControl::stress) continue;
    const double stress = w.force / wall_area(w.axis);
    // Too much stress pushes the wall outwards: +axis for the upper wall, -axis for the lower.
    const double error = stress - w.target_stress;
    // A wall touching nothing has no stiffness to scale by: it approaches at the bound.
    const double speed = w.servo_gain <= 0.0 && w.contacts == 0 && error < 0.0 ? -w.servo_max_speed
                         : w.servo_gain > 0.0
                             ? w.servo_gain * error
                             : error * wall_area(w.axis) /
                                   (std::max(w.contacts, 1) * law_.normal.k * w.servo_relax_time);
    const double outward = std::clamp(speed, -w.servo_max_speed, w.servo_max_speed);
    w.velocity = w.side == 1 ? outward : -outward;
  }
}

void Simulation::step() {
  const double dt = options_.dt;
  const double half = 0.5 * dt;
  const std::size_t n = particles.size();
  Particles& P = particles;
  const int threads = threads_for(options_.threads, particles.size());
  // First half kick and drift, with the rebuild criterion (any displacement since the last
  // rebuild above skin/2) in the same pass.
  const double limit2 = 0.25 * options_.skin * options_.skin;
  const V3* ref = reference_.data();
  int exceeded = 0;
#pragma omp parallel for num_threads(threads) reduction(| : exceeded) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    P.velocity[i] += (half * P.inv_mass[i]) * P.force[i];
    P.angular_velocity[i] += (half * P.inv_inertia[i]) * P.torque[i];
    P.position[i] += dt * P.velocity[i];
    const V3 d = P.position[i] - ref[i];
    exceeded |= dot(d, d) > limit2 ? 1 : 0;
  }
  move_walls();
  if (exceeded != 0) rebuild_pairs();
  pair_forces();
  gather_forces(true);  // with the second half kick
  update_servos();
  time += dt;
  ++steps;
}

}  // namespace liquefy::dem
