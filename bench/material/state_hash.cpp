// Bitwise fingerprint of the SANISAND update on the workloads of bench_material: every state
// (all bytes), the status, sub-increment and iteration counts and, where requested, the
// tangent of every increment are hashed (FNV-1a) along the replay. An optimisation of the
// kernel that claims to leave results unchanged must leave every line of this output unchanged.
// The histories are recorded with explicit options (not the defaults, which may change) so the
// fingerprint depends only on the kernel.
//
//   build/release/bench/material/state_hash > before.txt   (then after; diff the two)
//
// A change that moves round-off changes every hash; how far it moves the results is measured
// by writing the stress path of every replay with one build and comparing with the other:
//
//   before/state_hash --write-paths /tmp/paths.bin     (all six stress components, every increment)
//   after/state_hash --compare-paths /tmp/paths.bin
//
// which prints, per workload and option set, the largest |Δσ| / |σ| along the replay, the
// first increment where it exceeds 1e-9, and the largest |Δσ| / p0 over the whole replay.
//
// where the replay requests a tangent, the largest |ΔC| / |C| of the tangents too.
//
// The histories are recorded by the library under test, so a change of the tangent (the drained
// triaxial holds its lateral stress by Newton on it) changes the drained history itself. To
// compare the updates on the very same increments, one build writes its histories and both
// replay them:
//
//   before/state_hash --write-histories /tmp/histories.bin > before.txt
//   after/state_hash --read-histories /tmp/histories.bin > after.txt   (then diff)
//
// Compare two builds of this same source only.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "io/binary.hpp"
#include "workloads.hpp"

using namespace liquefy;
using namespace liquefy::material;
using namespace liquefy::material::bench;

namespace {
struct Fingerprint {
  std::uint64_t h = io::fnv1a(nullptr, 0);
  template <class T>
  void add(const T& value) {
    h = io::fnv1a(reinterpret_cast<const char*>(&value), sizeof(T), h);
  }
};

/// The stress path (and tangents) of one build, streamed to (write) or from (compare) a file.
struct PathFile {
  std::FILE* file = nullptr;
  bool writing = false;
};

struct PathDeviation {
  double max_relative = 0.0;          ///< max |Δσ| / |σ|
  long first_above = -1;              ///< first increment with |Δσ| / |σ| > 1e-9
  double max_over_p0 = 0.0;           ///< max |Δσ| / p0
  double max_tangent_relative = 0.0;  ///< max |ΔC| / |C| (replays with a tangent)
};

/// The increments of every workload, written by one build and replayed by another.
void write_history(std::FILE* file, const Workload& w) {
  const auto count = static_cast<long long>(w.increments.size());
  std::fwrite(&count, sizeof count, 1, file);
  std::fwrite(w.increments.data(), sizeof(Sym3), w.increments.size(), file);
}

bool read_history(std::FILE* file, Workload& w) {
  long long count = 0;
  if (std::fread(&count, sizeof count, 1, file) != 1 || count < 0) return false;
  w.increments.resize(static_cast<std::size_t>(count));
  return std::fread(w.increments.data(), sizeof(Sym3), w.increments.size(), file) ==
         w.increments.size();
}

std::uint64_t replay_hash(const Workload& w, const IntegrationOptions& options, PathFile* paths,
                          PathDeviation& deviation) {
  Fingerprint fnv;
  SanisandState state = w.start;
  const double p0 = tensor::mean(w.start.stress);
  // The histories are recorded with the library under test, so the Sf DSS's (reversals by
  // stress, chaotic after liquefaction) can differ in length between builds: each path is
  // preceded by its length and compared over the common part.
  long long stored = static_cast<long long>(w.increments.size());
  if (paths != nullptr) {
    if (paths->writing) {
      std::fwrite(&stored, sizeof stored, 1, paths->file);
    } else if (std::fread(&stored, sizeof stored, 1, paths->file) != 1) {
      stored = 0;
    }
  }
  long increment = 0;
  for (const Sym3& d : w.increments) {
    const auto r = update(w.params, state, d, options);
    state = r.state;
    const bool with_tangent = options.tangent != TangentKind::none;
    if (paths != nullptr && increment < stored) {
      const Voigt6 stress = tensor::to_voigt_stress(state.stress);
      if (paths->writing) {
        std::fwrite(stress.data(), sizeof(double), 6, paths->file);
        if (with_tangent) std::fwrite(r.tangent.data(), sizeof(double), 36, paths->file);
      } else {
        Voigt6 other;
        if (std::fread(other.data(), sizeof(double), 6, paths->file) != 6) other.setConstant(NAN);
        if (with_tangent) {
          Mat6 other_tangent;
          if (std::fread(other_tangent.data(), sizeof(double), 36, paths->file) != 36)
            other_tangent.setConstant(NAN);
          const double tangent_difference = (r.tangent - other_tangent).norm() / r.tangent.norm();
          deviation.max_tangent_relative =
              std::max(deviation.max_tangent_relative,
                       std::isnan(tangent_difference) ? INFINITY : tangent_difference);
        }
        const double difference = (stress - other).norm();
        const double relative = difference / stress.norm();
        deviation.max_relative = std::max(deviation.max_relative, relative);
        if (deviation.first_above < 0 && !(relative <= 1e-9)) deviation.first_above = increment;
        deviation.max_over_p0 = std::max(deviation.max_over_p0, difference / p0);
      }
    }
    ++increment;
    fnv.add(state);
    fnv.add(r.info.status);
    fnv.add(r.info.substeps);
    fnv.add(r.info.iterations);
    fnv.add(r.info.yield_ratio);
    if (options.tangent != TangentKind::none) fnv.add(r.tangent);
  }
  if (paths != nullptr && !paths->writing && stored > increment) {
    const long per_increment = options.tangent != TangentKind::none ? 42 : 6;
    std::fseek(
        paths->file,
        static_cast<long>((stored - increment) * per_increment * static_cast<long>(sizeof(double))),
        SEEK_CUR);
  }
  return fnv.h;
}
}  // namespace

int main(int argc, char** argv) {
  PathFile path_file;
  std::FILE* histories = nullptr;
  bool writing_histories = false;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    const auto is = [&](const char* flag) { return std::strcmp(argv[i], flag) == 0 && has_value; };
    if (is("--write-paths") || is("--compare-paths")) {
      path_file.writing = std::strcmp(argv[i], "--write-paths") == 0;
      path_file.file = std::fopen(argv[++i], path_file.writing ? "wb" : "rb");
      if (path_file.file == nullptr) {
        std::fprintf(stderr, "cannot open %s\n", argv[i]);
        return 1;
      }
    } else if (is("--write-histories") || is("--read-histories")) {
      writing_histories = std::strcmp(argv[i], "--write-histories") == 0;
      histories = std::fopen(argv[++i], writing_histories ? "wb" : "rb");
      if (histories == nullptr) {
        std::fprintf(stderr, "cannot open %s\n", argv[i]);
        return 1;
      }
    } else {
      std::fprintf(stderr,
                   "usage: %s [--write-paths FILE | --compare-paths FILE] "
                   "[--write-histories FILE | --read-histories FILE]\n",
                   argv[0]);
      return 1;
    }
  }
  PathFile* paths = path_file.file != nullptr ? &path_file : nullptr;
  struct Case {
    const char* name;
    IntegrationOptions options;
  };
  IntegrationOptions midpoint3 = kCuttingPlane;
  midpoint3.substep_tolerance = 3e-3;
  midpoint3.kernel = PlasticKernel::midpoint;
  IntegrationOptions midpoint7 = midpoint3;
  midpoint7.substep_tolerance = 7e-3;
  const Case cases[] = {{"cutting_plane_1e-3", kCuttingPlane},
                        {"midpoint_3e-3", midpoint3},
                        {"midpoint_7e-3", midpoint7},
                        {"cutting_plane_1e-3_tangent", with_tangent(kCuttingPlane)},
                        {"default", IntegrationOptions{}}};
  for (const NamedWorkload& workload : benchmark_workloads()) {
    Workload w = workload.history();
    if (histories != nullptr && writing_histories) write_history(histories, w);
    if (histories != nullptr && !writing_histories && !read_history(histories, w)) {
      std::fprintf(stderr, "history file ends before %s\n", workload.name);
      return 1;
    }
    for (const Case& c : cases) {
      PathDeviation deviation;
      const std::uint64_t hash = replay_hash(w, c.options, paths, deviation);
      std::printf("%-32s %-28s %zu %016llx", workload.name, c.name, w.increments.size(),
                  static_cast<unsigned long long>(hash));
      if (paths != nullptr && !path_file.writing) {
        std::printf("  max|dsigma|/|sigma| %.2e  first>1e-9 at %ld  max|dsigma|/p0 %.2e",
                    deviation.max_relative, deviation.first_above, deviation.max_over_p0);
        if (c.options.tangent != TangentKind::none)
          std::printf("  max|dC|/|C| %.2e", deviation.max_tangent_relative);
      }
      std::printf("\n");
    }
  }
  if (path_file.file != nullptr) std::fclose(path_file.file);
  if (histories != nullptr) std::fclose(histories);
  return 0;
}
