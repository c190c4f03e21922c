#include "dem/pair_kernel.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstring>

namespace liquefy::dem {

namespace {
// Per touching pair of a chunk (in compacted order), what the overlap test computed and the
// vector kernel needs again: d = x_i - x_j and the radii.
struct PairGeometry {
  double *dx, *dy, *dz, *ri, *rj;
};
// Pairs per chunk of the pair pass: small enough that what the overlap test loaded is still
// in L1 when the kernel runs.
constexpr std::size_t geometry_chunk = 1024;
}  // namespace

// Only the functions defined between push and pop are compiled for AVX2 / AVX-512; inline
// functions from the headers above keep the baseline target (no AVX code can leak into the
// rest of the binary through a shared inline definition).
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
#define LIQUEFY_LANES 4
#define LIQUEFY_LANES_NS lanes4
#include "dem/pair_kernel_lanes.inc"
#undef LIQUEFY_LANES
#undef LIQUEFY_LANES_NS
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f")
#endif
#define LIQUEFY_LANES 8
#define LIQUEFY_LANES_NS lanes8
#include "dem/pair_kernel_lanes.inc"
#undef LIQUEFY_LANES
#undef LIQUEFY_LANES_NS
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

bool pair_kernel_supported(PairKernel kernel) {
  switch (kernel) {
    case PairKernel::automatic:
    case PairKernel::scalar:
      return true;
    case PairKernel::avx2:
      return __builtin_cpu_supports("avx2");
    case PairKernel::avx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
}

PairKernel resolve_pair_kernel(PairKernel kernel) {
  if (kernel != PairKernel::automatic) return kernel;
  if (pair_kernel_supported(PairKernel::avx512)) return PairKernel::avx512;
  if (pair_kernel_supported(PairKernel::avx2)) return PairKernel::avx2;
  return PairKernel::scalar;
}

const char* pair_kernel_name(PairKernel kernel) {
  switch (kernel) {
    case PairKernel::automatic:
      return "automatic";
    case PairKernel::scalar:
      return "scalar";
    case PairKernel::avx2:
      return "avx2";
    case PairKernel::avx512:
      return "avx512";
  }
  return "?";
}

namespace {

// lanesN::compact() one pair at a time.
std::size_t compact_scalar(const PairKernelData& D, std::size_t begin, std::size_t end,
                           std::uint32_t* touching) {
  std::size_t count = 0;
  for (std::size_t p = begin; p < end; ++p) {
    const std::uint32_t a = D.i[p], b = D.j[p];
    const V3 d = D.position[a] - D.position[b];
    const double sum_r = D.radius[a] + D.radius[b];
    const bool touches = !(dot(d, d) >= sum_r * sum_r);
    // Written always, kept when touching: touching and listed-only pairs alternate
    // unpredictably, a branch would mispredict.
    touching[count] = static_cast<std::uint32_t>(p);
    count += touches ? 1 : 0;
    // Both conditions are unpredictable alone, their conjunction (a contact that just
    // separated) is rare: no branch on either alone.
    if (static_cast<int>(D.state[p] != 0) & static_cast<int>(!touches)) {
      D.history[p] = ContactHistory{};
      D.state[p] = 0;
    }
  }
  return count;
}

bool fits_vector_offsets(std::size_t pairs, std::size_t particles) {
  // The vector loads index with 32-bit offsets (pair index x 9, particle id x 3).
  constexpr std::size_t max_offset = 0x7fffffff;
  return pairs <= max_offset / 9 && particles <= max_offset / 3;
}

}  // namespace

void touching_pair_forces(PairKernel kernel, const ContactLaw& law, double dt,
                          const PairKernelData& D, const std::uint32_t* touching, std::size_t count,
                          std::size_t pairs, std::size_t particles) {
  if (!fits_vector_offsets(pairs, particles)) kernel = PairKernel::scalar;
  if (kernel == PairKernel::avx2 || kernel == PairKernel::avx512) {
    // The geometry compact() would have left, chunk by chunk (same subtraction).
    alignas(64) double geometry[5][geometry_chunk + 8];
    const PairGeometry g{geometry[0], geometry[1], geometry[2], geometry[3], geometry[4]};
    for (std::size_t c = 0; c < count; c += geometry_chunk) {
      const std::size_t n = std::min(count - c, geometry_chunk);
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t p = touching[c + k];
        const V3 d = D.position[D.i[p]] - D.position[D.j[p]];
        g.dx[k] = d.x;
        g.dy[k] = d.y;
        g.dz[k] = d.z;
        g.ri[k] = D.radius[D.i[p]];
        g.rj[k] = D.radius[D.j[p]];
      }
      if (kernel == PairKernel::avx512)
        lanes8::run(law, dt, D, touching + c, n, g);
      else
        lanes4::run(law, dt, D, touching + c, n, g);
    }
    return;
  }
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t p = touching[k], a = D.i[p], b = D.j[p];
    const PairInput in{
        D.position[a],         D.position[b], D.velocity[a], D.velocity[b], D.angular_velocity[a],
        D.angular_velocity[b], D.radius[a],   D.radius[b],   0.0,           0.0};
    const PairOutput out = contact_pair(law, in, D.constants[p], D.history[p], dt);
    D.force_i[p] = out.force_i;
    D.torque_i[p] = out.torque_i;
    D.torque_j[p] = out.torque_j;
    D.normal_force[p] = out.normal_force;
    D.state[p] = static_cast<std::uint8_t>((out.touching ? pair_state_touching : 0) |
                                           (out.sliding ? pair_state_sliding : 0));
  }
}

void evaluate_pairs(PairKernel kernel, const ContactLaw& law, double dt, const PairKernelData& D,
                    std::size_t begin, std::size_t end, std::uint32_t* scratch, std::size_t pairs,
                    std::size_t particles) {
  if (begin >= end) return;
  if (!fits_vector_offsets(pairs, particles)) kernel = PairKernel::scalar;
  constexpr std::size_t chunk = geometry_chunk;
  alignas(64) double geometry[5][chunk + 8];  // + 8: whole registers stored at the count
  const PairGeometry g{geometry[0], geometry[1], geometry[2], geometry[3], geometry[4]};
  for (std::size_t c = begin; c < end; c += chunk) {
    const std::size_t e = std::min(end, c + chunk);
    switch (kernel) {
      case PairKernel::avx512:
        lanes8::run(law, dt, D, scratch, lanes8::compact(D, c, e, scratch, g), g);
        break;
      case PairKernel::avx2:
        lanes4::run(law, dt, D, scratch, lanes4::compact(D, c, e, scratch, g), g);
        break;
      case PairKernel::automatic:
      case PairKernel::scalar:
        touching_pair_forces(PairKernel::scalar, law, dt, D, scratch,
                             compact_scalar(D, c, e, scratch), pairs, particles);
        break;
    }
  }
}

void sum_pair_forces(PairKernel kernel, const PairSums& S, std::size_t begin, std::size_t end,
                     V3* force, V3* torque) {
  if (kernel == PairKernel::avx2 || kernel == PairKernel::avx512) {
    lanes4::sum_pair_forces(S, begin, end, force, torque);
    return;
  }
  for (std::size_t i = begin; i < end; ++i) {
    V3 f{}, t{};
    // Touching and listed-only pairs are mixed unpredictably: a 0/1 weight instead of a
    // branch (the slots of non-touching pairs hold finite stale values, so they add zeros).
    for (std::uint32_t p = S.as_i_offset[i]; p < S.as_i_offset[i + 1]; ++p) {
      const double w = static_cast<double>(S.state[p] & pair_state_touching);
      f += w * S.force_i[p];
      t += w * S.torque_i[p];
    }
    for (std::uint32_t k = S.as_j_offset[i]; k < S.as_j_offset[i + 1]; ++k) {
      const std::uint32_t p = S.as_j_pair[k];
      const double w = static_cast<double>(S.state[p] & pair_state_touching);
      f -= w * S.force_i[p];
      t += w * S.torque_j[p];
    }
    force[i] = f;
    torque[i] = t;
  }
}

}  // namespace liquefy::dem
