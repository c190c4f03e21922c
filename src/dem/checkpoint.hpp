#pragma once
// One binary file that restores a run exactly: particles (with the forces of the last
// evaluation, which velocity Verlet's first half-kick needs), the pair list with contact
// histories and the positions of the last rebuild, walls, contact parameters, protocol
// state, RNG and the recorder's schedule. Every record is a byte copy of a trivially
// copyable type; a trailing FNV-1a checksum detects truncated or corrupted files.

#include <array>
#include <cstdint>
#include <filesystem>
#include <type_traits>

#include "dem/protocol.hpp"
#include "dem/simulation.hpp"

namespace liquefy::dem {

struct CheckpointExtras {
  std::array<std::uint64_t, 4> rng{};
  ProtocolState protocol;
  double next_record_time = 0.0;
  double next_vtk_time = 0.0;
  double next_checkpoint_time = 0.0;
  double last_q = 0.0, last_eps_q = 0.0;  ///< previous recorded sample (tangent modulus)
  std::uint64_t vtk_index = 0;
};
static_assert(std::is_trivially_copyable_v<CheckpointExtras>);

/// Writes atomically (temporary file + rename).
void save_checkpoint(const std::filesystem::path& path, const Simulation& sim,
                     const CheckpointExtras& extras);
/// Replaces the whole dynamic state of `sim`; input errors for a missing, foreign,
/// truncated or corrupted file.
void load_checkpoint(const std::filesystem::path& path, Simulation& sim, CheckpointExtras& extras);

}  // namespace liquefy::dem
