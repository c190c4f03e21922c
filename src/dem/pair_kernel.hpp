#pragma once
// The contact kernel across pairs: the same operations as contact_pair(), in the same order,
// on several pairs at once (AVX2: 4 doubles per register, AVX-512: 8). IEEE add, multiply,
// divide and square root are correctly rounded per lane and nothing is contracted to FMA
// (the dem library is compiled with -ffp-contract=off and the vector code only targets
// avx2/avx512f), so every lane gives bitwise the scalar result: thread-count and restart
// identity hold whichever path runs (tested: Simulation.SimdPairKernelsMatchTheScalarKernel).
// The vector code is compiled for its instruction set only inside pair_kernel.cpp and
// chosen at run time, so the binary still runs on a CPU without AVX2 (scalar path).

#include <cstddef>
#include <cstdint>

#include "dem/contact_law.hpp"

namespace liquefy::dem {

enum class PairKernel : std::uint8_t {
  automatic,  ///< the widest path the CPU supports
  scalar,     ///< contact_pair() per pair
  avx2,       ///< 4 pairs per instruction
  avx512,     ///< 8 pairs per instruction
};

/// Simulation::Pairs::state bits.
inline constexpr std::uint8_t pair_state_touching = 1, pair_state_sliding = 2;

/// Whether this CPU (and build) can run `kernel`; scalar and automatic always can.
bool pair_kernel_supported(PairKernel kernel);
/// `automatic` resolved to a concrete path for this CPU.
PairKernel resolve_pair_kernel(PairKernel kernel);
const char* pair_kernel_name(PairKernel kernel);

/// Everything the kernel reads and writes, as raw arrays (particles by id, pairs by index).
struct PairKernelData {
  const V3 *position, *velocity, *angular_velocity;
  const double* radius;
  const std::uint32_t *i, *j;
  const PairConstants* constants;
  ContactHistory* history;
  V3 *force_i, *torque_i, *torque_j;
  double* normal_force;
  std::uint8_t* state;
};

/// Evaluates the pairs `touching[0..count)` (indices of overlapping pairs; the caller has
/// tested the overlap exactly as contact_pair() does) with `kernel` (not automatic), writing
/// each pair's outputs, history and state (touching bit, sliding bit) like the scalar loop.
/// `pairs` and `particles` are the array sizes (beyond 32-bit vector offsets: scalar).
void touching_pair_forces(PairKernel kernel, const ContactLaw& law, double dt,
                          const PairKernelData& data, const std::uint32_t* touching,
                          std::size_t count, std::size_t pairs, std::size_t particles);

/// The pair pass over the list range [begin, end): tests every pair for overlap (bit for bit
/// the test of contact_pair()), erases the history of pairs that separated, and evaluates
/// the touching ones with `kernel` (chunk by chunk, so the data stays in cache). `scratch`
/// has room for end - begin indices.
void evaluate_pairs(PairKernel kernel, const ContactLaw& law, double dt, const PairKernelData& data,
                    std::size_t begin, std::size_t end, std::uint32_t* scratch, std::size_t pairs,
                    std::size_t particles);

/// The per-particle gather's inputs: the pairs' outputs and where each particle is the i or
/// the j member (CSR over particles, pair order kept).
struct PairSums {
  const V3 *force_i, *torque_i, *torque_j;
  const std::uint8_t* state;
  const std::uint32_t *as_i_offset, *as_j_offset, *as_j_pair;
};
/// For particles [begin, end): force[i], torque[i] = the sums over i's touching pairs in
/// list order, first as the i member (+force_i, +torque_i) then as the j member (-force_i,
/// +torque_j), starting from zero. Any kernel but scalar uses 256-bit registers (AVX2
/// instruction set); every path gives the same bits.
void sum_pair_forces(PairKernel kernel, const PairSums& sums, std::size_t begin, std::size_t end,
                     V3* force, V3* torque);

}  // namespace liquefy::dem
