#include "continuum/study.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <ranges>
#include <set>
#include <thread>

#include "continuum/stage_runner.hpp"
#include "core/cancel.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "io/csv.hpp"
#include "io/run_manifest.hpp"

namespace liquefy::continuum {

namespace {

bool valid_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

/// The keys the runner owns (read on the base case) are accepted unread in a variant's copy.
void accept_runner_keys(io::TableReader& root) {
  (void)root.string("command", "continuum");
  if (auto t = root.optional_table("reduced")) t->accept_all();
  for (io::TableReader t : root.tables("check")) t.accept_all();
  for (io::TableReader t : root.tables("variant")) t.accept_all();
}

std::string csv_cell(double value) {
  return std::isfinite(value) ? fmt::format("{:.6g}", value) : std::string();
}

struct Member {
  VariantSpec spec;
  CaseConfig config;
  std::filesystem::path folder;
  std::map<std::string, double> quantities;
  bool done = false;
  bool interrupted = false;
  std::string error;
  ErrorKind error_kind = ErrorKind::internal;
  double wall_seconds = 0.0;
};

/// How many variants run at once and the OpenMP threads of each. The thread budget is
/// OMP_NUM_THREADS when set (OMP_NUM_THREADS=1: one variant after the other), else one per core.
/// Variants are independent runs with no barrier between them, so up to one per thread of the
/// budget run at once whatever the load; the team of each run follows the rule of `liquefy
/// continuum` (cmd_continuum.cpp): one thread when, without OMP_NUM_THREADS, the load average
/// already fills the cores (a second thread would make every step wait at its barriers for a
/// core: slower than one), else its share of the budget. Read here, not from
/// omp_get_max_threads(): the caller may have set that to one for the load already, which would
/// run the variants one after the other on a loaded machine.
struct StudyThreads {
  int workers = 1;
  int threads_each = 1;
};

StudyThreads study_threads(std::size_t variants) {
  const char* requested = std::getenv("OMP_NUM_THREADS");
  int budget = omp_get_num_procs();
  bool loaded = false;
  if (requested != nullptr && std::atoi(requested) > 0) {
    budget = std::atoi(requested);
  } else {
    double load = 0.0;
    loaded = getloadavg(&load, 1) == 1 && load > omp_get_num_procs() - 0.5;
  }
  StudyThreads plan;
  plan.workers = std::max(1, std::min(budget, static_cast<int>(variants)));
  plan.threads_each = loaded ? 1 : std::max(1, budget / plan.workers);
  return plan;
}

/// summary.csv (one row per quantity, one column per model, then the ratios to the first
/// model) and summary.json; the quantities `summary.<model>.<row>`, `summary.ratio.<model>.<row>`.
void write_summary(const std::vector<Member>& members, const std::filesystem::path& out_dir,
                   std::map<std::string, double>& quantities) {
  std::vector<std::vector<SummaryRow>> rows;
  std::vector<std::string> names;  // union, in order of first appearance
  for (const Member& m : members) {
    rows.push_back(m.done ? summary_rows(m.config, m.quantities) : std::vector<SummaryRow>{});
    for (const auto& [name, value] : rows.back()) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  const auto value_of = [&](std::size_t member, const std::string& name) {
    for (const auto& [n, v] : rows[member])
      if (n == name) return v;
    return std::nan("");
  };
  std::string csv = "quantity";
  for (const Member& m : members) csv += "," + m.spec.name;
  for (std::size_t i = 1; i < members.size(); ++i)
    csv += fmt::format(",ratio_{}_to_{}", members[i].spec.name, members[0].spec.name);
  csv += "\n";
  nlohmann::json json;
  const std::size_t k = members.front().config.output.statistics_stage;
  const auto& stages = members.front().config.stages;
  json["statistics_stage"] = {{"index", k}, {"name", k < stages.size() ? stages[k].name : ""}};
  const CaseConfig& config = members.front().config;
  std::vector<std::string> zones;
  for (const Recorder& r : config.recorders)
    if (r.kind == RecorderKind::zone) zones.push_back(r.name);
  json["frequency_hz"] = config.summary.frequency_hz;
  json["sensors"] = {{"displacement", config.summary.displacement},
                     {"pore_pressure", config.summary.pore_pressure},
                     {"acceleration", config.summary.acceleration},
                     {"zones", zones}};
  // SANISAND-Sf's thresholds, drawn on the zone histories.
  json["materials"] = nlohmann::json::object();
  for (const MaterialEntry& m : config.materials) {
    if (const auto* sand = std::get_if<material::SanisandParams>(&m.model)) {
      json["materials"][m.name] = {
          {"sf", sand->sf}, {"p_th_kpa", sand->p_th / 1e3}, {"p_inr_kpa", sand->p_inr / 1e3}};
    }
  }
  json["variants"] = nlohmann::json::array();
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Member& m = members[i];
    nlohmann::json values = nlohmann::json::object();
    for (const auto& [name, value] : rows[i]) {
      values[name] = value;
      quantities[fmt::format("summary.{}.{}", m.spec.name, name)] = value;
    }
    json["variants"].push_back({{"name", m.spec.name},
                                {"label", m.spec.label},
                                {"status", m.done          ? "ok"
                                           : m.interrupted ? "interrupted"
                                                           : "failed"},
                                {"error", m.error},
                                {"wall_s", m.wall_seconds},
                                {"quantities", values}});
  }
  json["ratios"] = nlohmann::json::object();
  for (const std::string& name : names) {
    csv += name;
    for (std::size_t i = 0; i < members.size(); ++i) csv += "," + csv_cell(value_of(i, name));
    const double first = value_of(0, name);
    for (std::size_t i = 1; i < members.size(); ++i) {
      // A location is not a magnitude: no ratio.
      const double ratio =
          name.find("_at_") == std::string::npos ? value_of(i, name) / first : std::nan("");
      csv += "," + csv_cell(ratio);
      if (std::isfinite(ratio)) {
        json["ratios"][members[i].spec.name][name] = ratio;
        quantities[fmt::format("summary.ratio.{}.{}", members[i].spec.name, name)] = ratio;
      }
    }
    csv += "\n";
  }
  io::write_file_atomically(out_dir / "summary.csv", csv);
  io::write_file_atomically(out_dir / "summary.json", json.dump(2) + "\n");
}

}  // namespace

std::vector<VariantSpec> read_variants(io::TableReader& root) {
  std::vector<VariantSpec> variants;
  std::set<std::string> seen;
  for (io::TableReader t : root.tables("variant")) {
    VariantSpec v;
    v.name = t.string("name");
    if (!valid_name(v.name) || !seen.insert(v.name).second) {
      ErrorContext context = t.context("name");
      context.value = v.name;
      context.allowed = "a unique name of a-z, 0-9, '_' and '-'";
      throw input_error("bad variant name", context);
    }
    v.label = t.string("label", v.name);
    v.overrides = t.strings("set", {});
    t.finish();
    variants.push_back(std::move(v));
  }
  // [study] variants = ["sf"]: run only these (e.g. one model of the study on all threads).
  if (auto t = root.optional_table("study")) {
    const std::vector<std::string> only = t->strings("variants", {});
    for (const std::string& name : only) {
      if (!seen.contains(name)) {
        ErrorContext context = t->context("variants");
        context.value = name;
        context.allowed = "names of the case's [[variant]]s";
        throw input_error(fmt::format("no [[variant]] named '{}'", name), context);
      }
    }
    t->finish();
    if (!only.empty()) {
      std::erase_if(variants, [&](const VariantSpec& v) {
        return std::find(only.begin(), only.end(), v.name) == only.end();
      });
    }
  }
  return variants;
}

std::vector<std::string> material_retry_warnings(const std::map<std::string, double>& quantities) {
  constexpr std::string_view key = "material_retries";
  std::vector<std::string> warnings;
  for (const auto& [name, value] : quantities) {
    // A run's total, not its per-stage shares (`stage.<k>.material_retries`) nor the study's
    // copies of it (`summary.<variant>.…`, `summary.ratio.<variant>.…`).
    const bool total =
        name == key || (name.ends_with(key) && name.size() > key.size() &&
                        name[name.size() - key.size() - 1] == '.' &&
                        name.find("stage.") == std::string::npos && !name.starts_with("summary."));
    if (!total || !(value > 0)) continue;
    const std::string run = name == key ? "the run" : name.substr(0, name.size() - key.size() - 1);
    warnings.push_back(fmt::format(
        "{}: {:.0f} material updates failed with the default integration and were retried "
        "(docs/continuum.md, \"Material update retries\"); stage.<k>.material_retries says where",
        run, value));
  }
  return warnings;
}

std::vector<SummaryRow> summary_rows(const CaseConfig& config,
                                     const std::map<std::string, double>& q) {
  std::vector<SummaryRow> rows;
  const auto add = [&](const std::string& name, const std::string& key) {
    if (auto it = q.find(key); it != q.end()) rows.emplace_back(name, it->second);
  };
  const std::size_t k = config.output.statistics_stage;
  const std::string stage = fmt::format("stage.{}.", k);
  for (const char* what : {"max_displacement_m", "max_displacement_ux_m", "max_displacement_uz_m",
                           "max_displacement_at_x_m", "max_displacement_at_z_m"})
    add(what, stage + what);
  for (const std::string& r : config.summary.displacement) {
    for (const char* axis : {"ux", "uz"}) {
      const auto u = q.find(fmt::format("{}{}.{}_m", stage, r, axis));
      const auto base = q.find(fmt::format("{}base_{}_m", stage, axis));
      if (u != q.end() && base != q.end())
        rows.emplace_back(fmt::format("{}.{}_rel_m", r, axis), u->second - base->second);
    }
  }
  for (const std::string& r : config.summary.pore_pressure) {
    add(r + ".r_u_max", stage + r + ".r_u.max");
    add(r + ".du_max_kpa", stage + r + ".du_kpa.max");
  }
  const std::string at = fmt::format(".sa_{:g}hz_g", config.summary.frequency_hz);
  for (const auto& [key, value] : q) {
    if (key.starts_with("input.") && key.ends_with(at)) rows.emplace_back(key, value);
  }
  for (const std::string& r : config.summary.acceleration) add(r + at, r + at);
  add("material_retries", "material_retries");
  return rows;
}

SlopeRunResult run_continuum_case(const io::CaseFile& file, io::TableReader& root,
                                  const std::filesystem::path& out_dir, bool quiet) {
  const std::vector<VariantSpec> variants = read_variants(root);
  // The base case is read (and validated) whole in either case.
  const CaseConfig base = read_case(root);
  SlopeRunResult result;
  if (variants.empty()) {
    if (base.restart_study) {
      throw input_error("restart.study is for a case with [[variant]]s",
                        {.file = file.file().string(), .key = "restart.study"});
    }
    StageRunResult run = run_stages(base, out_dir, quiet);
    result.quantities = std::move(run.quantities);
    result.interrupted = run.interrupted;
    std::vector<Member> one(1);
    one[0].spec.name = "model";
    one[0].config = base;
    one[0].quantities = result.quantities;
    one[0].done = !run.interrupted;
    if (one[0].done) write_summary(one, out_dir, result.quantities);
    return result;
  }
  result.result_type = "continuum_study";
  if (base.restart) {
    ErrorContext context = base.restart->context;
    context.allowed = "restart.study = \"<study folder>\" for a case with [[variant]]s";
    throw input_error(base.restart_study ? "give either checkpoint or study, not both"
                                         : "a study restarts each variant from its own folder",
                      context);
  }

  std::vector<Member> members(variants.size());
  std::vector<io::CaseFile> files;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    Member& m = members[i];
    m.spec = variants[i];
    m.folder = out_dir / m.spec.name;
    std::vector<std::string> overrides = m.spec.overrides;
    if (base.restart_study) {
      const auto checkpoint = *base.restart_study / m.spec.name / "checkpoint.ckpt";
      if (std::filesystem::exists(checkpoint))
        overrides.push_back(fmt::format("restart.checkpoint=\"{}\"",
                                        std::filesystem::absolute(checkpoint).string()));
    }
    try {
      files.push_back(io::CaseFile::parse(file.toml_text(), file.file().string(), overrides));
      io::TableReader variant_root = files.back().root();
      accept_runner_keys(variant_root);
      (void)read_variants(variant_root);
      m.config = read_case(variant_root);
    } catch (const Error& e) {
      throw Error(e.kind(), fmt::format("variant '{}': {}", m.spec.name, e.message()), e.context());
    }
    std::filesystem::create_directories(m.folder);
    io::write_file_atomically(m.folder / "case.toml", files.back().toml_text());
  }

  const StudyThreads plan = study_threads(members.size());
  const int workers = plan.workers;
  const int threads_each = plan.threads_each;
  if (!quiet) {
    // A loop, not views::transform: clang-14 (the fuzz preset) cannot use libstdc++ 12's
    // ranges.
    std::vector<std::string> names;
    for (const auto& variant : variants) names.push_back(variant.name);
    std::printf("study: %zu variants (%s), %d at a time with %d thread%s each\n", members.size(),
                fmt::format("{}", fmt::join(names, ", ")).c_str(), workers, threads_each,
                threads_each == 1 ? "" : "s");
  }
  std::vector<std::atomic<double>> fraction(members.size());
  for (auto& f : fraction) f.store(0.0);
  std::atomic<std::size_t> next{0}, finished{0};
  const auto worker = [&] {
    omp_set_num_threads(threads_each);
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= members.size()) return;
      Member& m = members[i];
      io::RunManifest manifest;
      manifest.command = "continuum";
      manifest.result_type = "continuum";
      manifest.case_file = std::filesystem::absolute(file.file()).lexically_normal().string();
      manifest.case_name = fmt::format("{} {}", file.name(), m.spec.name);
      manifest.resolved_case_json = files[i].resolved_json();
      manifest.overrides = m.spec.overrides;
      const auto start = std::chrono::steady_clock::now();
      try {
        manifest.write(m.folder);
        RunHooks hooks;
        hooks.log_prefix = fmt::format("[{}] ", m.spec.name);
        hooks.progress_bar = false;
        hooks.on_progress = [&fraction, i](double f) { fraction[i].store(f); };
        StageRunResult run = run_stages(m.config, m.folder, quiet, hooks);
        m.quantities = std::move(run.quantities);
        m.interrupted = run.interrupted;
        m.done = !run.interrupted;
      } catch (const Error& e) {
        m.error = e.what();
        m.error_kind = e.kind();
      } catch (const std::exception& e) {
        m.error = e.what();
      }
      m.wall_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      manifest.status = m.done          ? io::RunStatus::ok
                        : m.interrupted ? io::RunStatus::interrupted
                                        : io::RunStatus::failed;
      manifest.error_message = m.error;
      manifest.extra_json = fmt::format("{{\"wall_s\": {}}}", m.wall_seconds);
      manifest.end_time = std::chrono::system_clock::now();
      try {
        manifest.write(m.folder);
      } catch (const std::exception& e) {
        if (m.error.empty()) m.error = e.what();
      }
      if (!quiet) {
        std::printf("[%s] %s in %.1f s wall\n", m.spec.name.c_str(),
                    m.done ? "done" : (m.interrupted ? "interrupted" : "FAILED"), m.wall_seconds);
      }
      fraction[i].store(1.0);
      finished.fetch_add(1);
    }
  };
  {
    Progress progress("study", static_cast<double>(members.size()), "runs", {.quiet = quiet});
    std::vector<std::thread> pool;
    for (int t = 0; t < workers; ++t) pool.emplace_back(worker);
    while (finished.load() < members.size()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      double done = 0.0;
      for (const auto& f : fraction) done += f.load();
      progress.update(done);
    }
    for (auto& thread : pool) thread.join();
    progress.finish(cancel::requested() ? "interrupted" : "done");
  }

  for (const Member& m : members) {
    for (const auto& [key, value] : m.quantities)
      result.quantities[m.spec.name + "." + key] = value;
    result.interrupted = result.interrupted || m.interrupted;
  }
  write_summary(members, out_dir, result.quantities);
  for (const Member& m : members) {
    if (!m.error.empty())
      throw Error(m.error_kind, fmt::format("variant '{}': {}", m.spec.name, m.error));
  }
  return result;
}

}  // namespace liquefy::continuum
