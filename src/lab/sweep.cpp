#include "lab/sweep.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>
#include <utility>

#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/csv.hpp"
#include "io/run_manifest.hpp"

namespace liquefy::lab {
namespace {

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string number_cell(const std::map<std::string, double>& q, const std::string& key) {
  const auto it = q.find(key);
  return it == q.end() ? std::string{} : fmt::format("{}", it->second);
}

}  // namespace

unsigned sweep_threads(unsigned requested) {
  if (requested > 0) return requested;
  if (const char* env = std::getenv("LIQUEFY_THREADS")) {
    const int value = std::atoi(env);
    if (value > 0) return static_cast<unsigned>(value);
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

std::string sweep_literal(const toml::node& node) {
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = node.as_floating_point()) return fmt::format("{}", f->get());
  if (const auto* s = node.as_string()) return fmt::format("\"{}\"", s->get());
  return {};
}

std::vector<SweepAxis> read_sweep_axes(io::TableReader& reader, const toml::table* raw,
                                       std::string_view what) {
  reader.accept_all();
  std::vector<SweepAxis> axes;
  for (const std::string& key : reader.keys()) {
    const toml::node* node = raw ? raw->get(key) : nullptr;
    const toml::array* array = node ? node->as_array() : nullptr;
    if (array == nullptr || array->empty()) {
      throw input_error(fmt::format("a {} entry must be a non-empty array of values", what),
                        reader.context(key));
    }
    SweepAxis axis{key, {}};
    for (const auto& element : *array) {
      const std::string text = sweep_literal(element);
      if (text.empty()) {
        ErrorContext context = reader.context(key);
        context.allowed = "numbers, booleans or strings";
        throw input_error(fmt::format("a {} value must be a number, boolean or string", what),
                          context);
      }
      axis.values.push_back(text);
    }
    axes.push_back(std::move(axis));
  }
  return axes;
}

std::vector<SweepAxis> read_sweep(io::CaseFile& file) {
  auto root = file.root();
  auto sweep = root.optional_table("sweep");
  if (!sweep) return {};
  const toml::table parsed = toml::parse(file.toml_text(), file.file().string());
  return read_sweep_axes(*sweep, parsed["sweep"].as_table(), "[sweep]");
}

std::vector<std::vector<std::string>> sweep_members(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::string>> members{{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& member : members) {
      for (const auto& value : axis.values) {
        auto extended = member;
        extended.push_back(axis.key + "=" + value);
        next.push_back(std::move(extended));
      }
    }
    members = std::move(next);
  }
  return members;
}

const char* SweepMember::status() const {
  if (done) return "ok";
  if (cancelled) return "interrupted";
  if (!started) return "not_run";
  return "failed";
}

const std::vector<io::ColumnDoc>& sweep_stage_column_docs() {
  static const std::vector<io::ColumnDoc> columns{
      {"cycles_to_liquefaction",
       "N at initial liquefaction (r_u ≥ r_u_threshold, p′ ≤ "
       "liquefaction_p_ratio · p′_0 or p′ at the low-stress cut-off); empty when not reached"},
      {"cycles_to_gamma_sa_1pct", "N at which the single-amplitude strain first reaches 1 %"},
      {"cycles_to_gamma_sa_3pct", "N at which it first reaches 3 %"},
      {"cycles_to_gamma_sa_5pct", "N at which it first reaches 5 %"},
      {"half_cycles", "completed half-cycles of the stage"},
      {"final_l", "liquefaction factor l at the stage end"},
      {"max_r_u", "largest r_u in the stage"},
      {"min_p_kpa", "smallest p′ in the stage, kPa"},
      {"gamma_sf_total", "semifluidized shear strain γ_sf summed over the stage's half-cycles"},
  };
  return columns;
}

const std::vector<io::ColumnDoc>& sweep_member_column_docs() {
  static const std::vector<io::ColumnDoc> columns{
      {"member", "member index, from 0 (first [sweep] key varying slowest)"},
      {"folder", "the member's results folder, member-NN"},
      {"model", "the member's material label (model, preset, switches)"},
  };
  return columns;
}

const std::vector<io::ColumnDoc>& sweep_status_column_docs() {
  static const std::vector<io::ColumnDoc> columns{
      {"status", "ok, failed, interrupted or not_run (a stopped sweep never started it)"},
      {"error", "why the member failed; empty when ok"},
  };
  return columns;
}

std::vector<SweepMemberCase> read_sweep_members(io::CaseFile& base,
                                                const std::vector<SweepAxis>& axes) {
  const auto overrides = sweep_members(axes);
  const std::string text = base.toml_text();
  const std::string name = base.file().string();
  // The error for a swept key nothing reads, at its [sweep] entry (which may be a --set).
  const auto not_read = [&](const SweepAxis& axis, const io::CaseFile& member) {
    const auto sweep = base.root().optional_table("sweep");
    ErrorContext context = sweep ? sweep->context(axis.key)
                                 : ErrorContext{.file = base.file().string(), .key = axis.key};
    context.allowed = "a dotted key the case reads, e.g. stage.0.csr or material.sf";
    std::string hint = member.suggest_read_key(axis.key);
    if (hint.empty()) hint = base.suggest_read_key(axis.key);
    return input_error(
        hint.empty() ? fmt::format("the sweep key '{}' is not a key this case reads (its members "
                                   "would all be the same case)",
                                   axis.key)
                     : fmt::format("the sweep key '{}' is not a key this case reads; did you "
                                   "mean '{}'?",
                                   axis.key, hint),
        context);
  };
  std::vector<SweepMemberCase> members;
  members.reserve(overrides.size());
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    io::CaseFile file = io::CaseFile::parse(text, name, overrides[i]);
    try {
      auto root = file.root();
      LabCase lab_case = read_lab_case(root);
      root.accept_all();  // keys of the runner ([reduced], [[check]]) were validated on the base
      members.push_back({overrides[i], std::move(lab_case), file.resolved_json(), file.warnings()});
    } catch (const Error& e) {
      // An override of a key nothing reads shows up as the member's unknown key: it is the
      // sweep's key that is wrong. (A table the override creates, [integration], is read
      // only when present: the base not knowing a key proves nothing.)
      for (const SweepAxis& axis : axes) {
        if (e.kind() == ErrorKind::input && !base.is_known(axis.key) && !file.was_read(axis.key)) {
          throw not_read(axis, file);
        }
      }
      const auto typo = e.kind() == ErrorKind::input ? file.likely_typo() : std::nullopt;
      const Error& reported = typo ? *typo : e;
      std::string set;
      for (const auto& o : overrides[i]) set += " --set " + o;
      throw Error(reported.kind(),
                  fmt::format("sweep member {} ({}): {}", i, set.substr(1), reported.message()),
                  reported.context());
    }
    for (const SweepAxis& axis : axes) {
      if (!file.was_read(axis.key)) throw not_read(axis, file);
    }
  }
  return members;
}

std::vector<SweepMember> run_sweep(io::CaseFile& base, const std::vector<SweepAxis>& axes,
                                   const std::filesystem::path& out_dir,
                                   const SweepOptions& options) {
  std::vector<SweepMemberCase> cases = read_sweep_members(base, axes);
  const std::string name = base.file().string();
  std::vector<SweepMember> members(cases.size());
  const int width = cases.size() > 100 ? 3 : 2;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    members[i].overrides = cases[i].overrides;
    members[i].folder = fmt::format("member-{:0{}}", i, width);
    members[i].model_label = cases[i].lab_case.model_label;
    members[i].warnings = cases[i].warnings;
  }

  std::vector<std::atomic<double>> fraction(members.size());
  for (auto& f : fraction) f.store(0.0);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> finished{0};
  auto worker = [&] {
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= members.size()) return;
      SweepMember& member = members[i];
      if (cancel::requested()) {  // never started: no folder, no numbers
        fraction[i].store(1.0);
        finished.fetch_add(1);
        continue;
      }
      member.started = true;
      // Each member folder is a run of its own (plots overlay members by their run.json).
      io::RunManifest manifest;
      manifest.command = "lab";
      manifest.result_type = "lab";  // iso-error maps of members: lab_sweep draws them
      manifest.case_file = name;
      manifest.case_name = fmt::format("{} {}", base.name(), member.folder);
      manifest.overrides = member.overrides;
      manifest.resolved_case_json = cases[i].resolved_case_json;
      manifest.warnings = member.warnings;
      RunHooks hooks;
      hooks.cancelled = [] { return cancel::requested(); };
      hooks.on_progress = [&fraction, i](double f) { fraction[i].store(f); };
      try {
        RunOutput output = run_case(cases[i].lab_case, out_dir / member.folder, hooks);
        member.quantities = std::move(output.quantities);
        member.cancelled = output.result.cancelled;
        member.done = !member.cancelled;
      } catch (const std::exception& e) {
        member.error = e.what();
      }
      manifest.status = member.done        ? io::RunStatus::ok
                        : member.cancelled ? io::RunStatus::interrupted
                                           : io::RunStatus::failed;
      manifest.error_message = member.error;
      manifest.end_time = std::chrono::system_clock::now();
      try {
        manifest.write(out_dir / member.folder);
      } catch (const std::exception& e) {
        if (member.error.empty()) member.error = e.what();
      }
      fraction[i].store(1.0);
      finished.fetch_add(1);
    }
  };
  const unsigned threads =
      std::min<unsigned>(sweep_threads(options.threads), static_cast<unsigned>(members.size()));
  {
    ProgressOptions progress_options;
    progress_options.quiet = options.quiet;
    Progress progress("lab sweep", static_cast<double>(members.size()), "runs", progress_options);
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    while (finished.load() < members.size()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      double done = 0.0;
      for (const auto& f : fraction) done += f.load();
      progress.update(done);
    }
    for (auto& thread : pool) thread.join();
    std::size_t completed = 0;
    for (const auto& m : members) completed += m.done ? 1 : 0;
    progress.finish(fmt::format("{}: {} of {} members completed",
                                cancel::requested() ? "interrupted" : "done", completed,
                                members.size()));
  }

  // sweep.csv: one row per member, the swept values then each stage's metrics.
  std::size_t stages = 0;
  for (const auto& c : cases) stages = std::max(stages, c.lab_case.test.stages.size());
  std::ostringstream csv;
  const char* separator = "";
  for (const auto& c : sweep_member_column_docs()) csv << std::exchange(separator, ",") << c.name;
  for (const auto& axis : axes) csv << ',' << csv_cell(axis.key);
  for (std::size_t k = 0; k < stages; ++k) {
    for (const auto& m : sweep_stage_column_docs()) csv << ",stage." << k << '.' << m.name;
  }
  for (const auto& c : sweep_status_column_docs()) csv << ',' << c.name;
  csv << '\n';
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto& member = members[i];
    csv << i << ',' << member.folder << ',' << csv_cell(member.model_label);
    for (const auto& o : member.overrides) {
      std::string value = o.substr(o.find('=') + 1);
      if (value.size() >= 2 && value.front() == '"') value = value.substr(1, value.size() - 2);
      csv << ',' << csv_cell(value);
    }
    for (std::size_t k = 0; k < stages; ++k) {
      for (const auto& m : sweep_stage_column_docs()) {
        // Only a completed member has metrics: a partial count would pass for a result.
        csv << ','
            << (member.done ? number_cell(member.quantities, fmt::format("stage.{}.{}", k, m.name))
                            : std::string{});
      }
    }
    csv << ',' << member.status() << ',' << csv_cell(member.error) << '\n';
  }
  io::write_file_atomically(out_dir / "sweep.csv", csv.str());
  return members;
}

}  // namespace liquefy::lab
