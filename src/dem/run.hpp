#pragma once
// A complete DEM run as data: where the packing comes from, the contact law, the time step,
// the protocol and what to write. run() executes it into a folder: dem.csv (time series),
// half_cycles.csv, packing files, VTK snapshots and checkpoints.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/contact_law.hpp"
#include "dem/protocol.hpp"
#include "dem/sample.hpp"
#include "io/csv.hpp"

namespace liquefy::dem {

enum class SampleSource { lattice, file, sample, checkpoint };

struct SampleConfig {
  SampleSource source = SampleSource::lattice;
  LatticeSpec lattice;
  std::uint64_t seed = 1;
  std::filesystem::path file;        ///< particle file or checkpoint
  std::optional<V3> box_lo, box_hi;  ///< particle files: the wall box (default: tight bounding box)
  double allowed_overlap = 0.0;      ///< particle files: tolerated overlap / smaller radius
};

struct OutputConfig {
  double record_interval = 1e-4;  ///< simulated seconds between CSV rows
  double vtk_interval = 0.0;      ///< simulated seconds between snapshots (0: start and end only)
  bool vtk = true;
  double checkpoint_interval = 0.0;  ///< simulated seconds between checkpoints (0: only at the end)
  bool final_checkpoint = true;
};

struct RunConfig {
  SampleConfig sample;
  ContactParams contact;
  double dt = 0.0;            ///< 0: dt_fraction * t_c of the lightest pair
  double dt_fraction = 0.02;  ///< default 1/50 of t_c
  double skin = 0.0;          ///< Verlet skin [m]; 0: half the smallest radius
  int threads = 0;
  ProtocolConfig protocol;
  OutputConfig output;
};

/// The columns of dem.csv and half_cycles.csv in order, each with its meaning
/// (`liquefy columns`, docs/results.md).
const std::vector<io::ColumnDoc>& series_column_docs();
const std::vector<io::ColumnDoc>& half_cycle_column_docs();

/// Shortest contact duration in a sample (the two lightest particles) for the given law.
double shortest_contact_duration(const ContactParams& contact, const Particles& particles);

/// Time step checks: an input error when dt exceeds the stability bound t_c / 5, a warning
/// (returned) when it exceeds the safe fraction t_c / 20.
std::optional<std::string> check_time_step(double dt, double t_c, const std::string& key);

struct RunSummary {
  std::map<std::string, double> quantities;
  std::vector<std::string> warnings;
  std::string stop_reason;
  bool interrupted = false;
  double wall_seconds = 0.0;
  std::uint64_t steps = 0;
  std::size_t particles = 0;
};

/// The simulation built from a config (generation, particle file or checkpoint) with its
/// initial state validated. Exposed for tests and benchmarks.
struct Prepared {
  std::unique_ptr<Simulation> sim;
  Protocol protocol{ProtocolConfig{}};
  Rng rng;
  CheckpointExtras extras;
  std::vector<std::string> warnings;
  bool restarted = false;
};
Prepared prepare(const RunConfig& config);

RunSummary run(const RunConfig& config, const std::filesystem::path& out_dir, bool quiet);

}  // namespace liquefy::dem
