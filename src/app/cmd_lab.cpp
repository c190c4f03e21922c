// `liquefy lab CASE.toml`: one element test, or a sweep of them, from a case file.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "core/cancel.hpp"
#include "core/progress.hpp"
#include "lab/case.hpp"
#include "lab/output.hpp"
#include "lab/sweep.hpp"

namespace {

using namespace liquefy;

/// "initial liquefaction at N = 5.5, γ_SA = 3 % at N = 8, final r_u = 0.99, min p′ = 1.2 kPa"
/// for the last cyclic stage; for a test without one, the last stage's end state (q, ε_a, ε_v
/// drained; q, p′, r_u undrained): what an engineer reads first.
std::string headline(const lab::LabCase& lab_case, const lab::TestResult& result,
                     const std::map<std::string, double>& quantities) {
  if (result.stages.empty()) return {};
  std::size_t k = result.stages.size() - 1;
  for (std::size_t i = 0; i < result.stages.size() && i < lab_case.test.stages.size(); ++i) {
    if (lab_case.test.stages[i].cyclic()) k = i;
  }
  const lab::StageMetrics& m = result.stages[k];
  const bool known = k < lab_case.test.stages.size();
  const bool cyclic = known && lab_case.test.stages[k].cyclic();
  std::vector<std::string> parts;
  if (cyclic) {
    parts.push_back(m.cycles_to_liquefaction
                        ? fmt::format("initial liquefaction at N = {:g}", *m.cycles_to_liquefaction)
                        : fmt::format("no initial liquefaction in N = {:g}", 0.5 * m.half_cycles));
    const auto& criteria = lab_case.test.stages[k].metrics.amplitude_criteria;
    for (std::size_t i = 0; i < criteria.size() && i < m.cycles_to_amplitude.size(); ++i) {
      if (std::abs(criteria[i] - 0.03) > 1e-12) continue;
      const char* name =
          lab_case.test.stages[k].type == lab::StageType::triaxial ? "ε_a,SA" : "γ_SA";
      parts.push_back(m.cycles_to_amplitude[i]
                          ? fmt::format("{} = 3 % at N = {:g}", name, *m.cycles_to_amplitude[i])
                          : fmt::format("{} < 3 %", name));
    }
    parts.push_back(fmt::format("final r_u = {:.3g}", m.final_ru));
    parts.push_back(fmt::format("min p′ = {:.4g} kPa", m.min_p * 1e-3));
  } else {
    auto final_value = [&](const char* column) -> std::optional<double> {
      const auto it = quantities.find(fmt::format("stage.{}.final.{}", k, column));
      if (it == quantities.end()) return std::nullopt;
      return it->second;
    };
    const bool drained = known && lab_case.test.stages[k].drainage == lab::Drainage::drained;
    if (const auto q = final_value("q_kpa"))
      parts.push_back(fmt::format("final q = {:.4g} kPa", *q));
    if (drained) {
      if (const auto a = final_value("eps_a"))
        parts.push_back(fmt::format("ε_a = {:.3g} %", 100 * *a));
      if (const auto v = final_value("eps_v"))
        parts.push_back(fmt::format("ε_v = {:.3g} %", 100 * *v));
    } else {
      if (const auto p = final_value("p_kpa")) parts.push_back(fmt::format("p′ = {:.4g} kPa", *p));
      parts.push_back(fmt::format("r_u = {:.3g}", m.final_ru));
    }
  }
  std::string text;
  for (const auto& p : parts) text += (text.empty() ? "" : ", ") + p;
  return text;
}

/// The note a run summary carries when SANISAND-Sf's l first grew with p_in still at about the
/// initial p0 (no reversal had lowered it): p_cyc = (p_in/p_inr)^a is then at its largest and l
/// saturates within a few steps. The source's rule, so it is reported, not changed.
std::string semifluidized_note(const std::string& who, int stage, double p_in_kpa, double p_cyc) {
  return fmt::format(
      "{}stage {}: l first grew with p_in = {:.4g} kPa, still about the initial "
      "p0 (no load reversal had lowered it): p_cyc = (p_in/p_inr)^a = {:.3g}, so l "
      "grows that much faster than after later reversals (the source's rule)",
      who, stage, p_in_kpa, p_cyc);
}

void run_single(app::RunContext& ctx, const lab::LabCase& lab_case) {
  ProgressOptions options;
  options.quiet = ctx.quiet;
  Progress progress("lab " + ctx.case_file.name(), 100.0, "%", options);
  lab::RunHooks hooks;
  hooks.on_progress = [&](double fraction) { progress.update(100.0 * fraction); };
  hooks.cancelled = [] { return cancel::requested(); };
  const lab::RunOutput output = lab::run_case(lab_case, ctx.out_dir, hooks);
  progress.finish(output.result.cancelled ? "interrupted" : "done");
  ctx.headline = headline(lab_case, output.result, output.quantities);
  ctx.quantities.insert(output.quantities.begin(), output.quantities.end());
  nlohmann::json summary;
  summary["model"] = lab_case.model_label;
  summary["steps"] = output.result.steps;
  summary["results"] = "results.csv";
  summary["metrics"] = "metrics.json";
  summary["warnings"] = lab_case.warnings;
  summary["material"] = material::material_json(lab_case.material);
  std::vector<std::string> notes;
  for (std::size_t k = 0; k < output.result.stages.size(); ++k) {
    const auto& entry = output.result.stages[k].first_semifluidized;
    if (entry && entry->p_in_near_p0) {
      notes.push_back(
          semifluidized_note("", static_cast<int>(k), entry->p_in * 1e-3, entry->p_cyc));
    }
  }
  for (const auto& note : notes) {
    if (!ctx.quiet) fmt::print(stderr, "note: {}\n", note);
  }
  summary["notes"] = notes;
  ctx.manifest.result_type = lab_case.iso_error ? "lab_iso_error" : "lab";
  ctx.manifest.extra_json = summary.dump();
}

/// sweep.min.<q>, sweep.max.<q>, sweep.spread.<q> = (max − min) / max |q| and
/// sweep.last_change.<q> (last two members) over the members that all report <q>: how far
/// apart the members are (convergence studies check these).
void add_sweep_aggregates(const std::vector<lab::SweepMember>& members,
                          std::map<std::string, double>& quantities) {
  if (members.empty()) return;
  for (const auto& [name, first] : members.front().quantities) {
    double low = first, high = first, largest = std::abs(first);
    bool everywhere = true;
    for (const auto& member : members) {
      const auto it = member.quantities.find(name);
      if (it == member.quantities.end()) {
        everywhere = false;
        break;
      }
      low = std::min(low, it->second);
      high = std::max(high, it->second);
      largest = std::max(largest, std::abs(it->second));
    }
    if (!everywhere) continue;
    quantities["sweep.min." + name] = low;
    quantities["sweep.max." + name] = high;
    quantities["sweep.spread." + name] = largest > 0.0 ? (high - low) / largest : 0.0;
    // For a refinement sweep ordered coarse → fine: the change between the last two members.
    if (members.size() >= 2) {
      const double last = members.back().quantities.at(name);
      const double before = members[members.size() - 2].quantities.at(name);
      const double reference = std::max(std::abs(last), std::abs(before));
      quantities["sweep.last_change." + name] =
          reference > 0.0 ? std::abs(last - before) / reference : 0.0;
    }
  }
}

/// sweep.trend.<q>: +1 when <q> strictly increases along the last swept key in every
/// combination of the other keys (every run of consecutive members over that key), −1 when it
/// strictly decreases in every one, 0 otherwise; absent when a member lacks <q>. The trend
/// checks of the sensitivity examples ("γ_sf rises with x") read it.
void add_sweep_trends(const std::vector<lab::SweepMember>& members,
                      const std::vector<lab::SweepAxis>& axes,
                      std::map<std::string, double>& quantities) {
  if (members.size() < 2 || axes.empty()) return;
  const std::size_t run = axes.back().values.size();
  if (run < 2 || members.size() % run != 0) return;
  for (const auto& [name, first] : members.front().quantities) {
    bool rising = true, falling = true, everywhere = true;
    for (std::size_t start = 0; start < members.size() && everywhere; start += run) {
      for (std::size_t i = start + 1; i < start + run; ++i) {
        const auto a = members[i - 1].quantities.find(name);
        const auto b = members[i].quantities.find(name);
        if (a == members[i - 1].quantities.end() || b == members[i].quantities.end()) {
          everywhere = false;
          break;
        }
        rising = rising && b->second > a->second;
        falling = falling && b->second < a->second;
      }
    }
    if (!everywhere) continue;
    quantities["sweep.trend." + name] = rising ? 1.0 : falling ? -1.0 : 0.0;
  }
}

/// "3 of 3 members ok; initial liquefaction at N = 12.5 / 6 / – (member 0 / 1 / 2)", the
/// last stage with a cycles_to_liquefaction in each member.
std::string sweep_headline(const std::vector<lab::SweepMember>& members) {
  const auto ok = std::count_if(members.begin(), members.end(), [](const lab::SweepMember& m) {
    return std::string_view(m.status()) == "ok";
  });
  std::string text = fmt::format("{} of {} members ok", ok, members.size());
  std::vector<std::string> cycles;
  bool any = false;
  for (const auto& member : members) {
    std::optional<double> n;
    for (int k = 0; member.quantities.count(fmt::format("stage.{}.steps", k)) > 0; ++k) {
      const auto it = member.quantities.find(fmt::format("stage.{}.cycles_to_liquefaction", k));
      if (it != member.quantities.end()) n = it->second;
    }
    any = any || n.has_value();
    cycles.push_back(n ? fmt::format("{:g}", *n) : "–");
  }
  if (!any) return text;
  std::string list, indices;
  for (std::size_t i = 0; i < cycles.size(); ++i) {
    list += (i == 0 ? "" : " / ") + cycles[i];
    indices += (i == 0 ? "" : " / ") + std::to_string(i);
  }
  return text + fmt::format("; initial liquefaction at N = {} (member {})", list, indices);
}

void run_sweep(app::RunContext& ctx, const std::vector<lab::SweepAxis>& axes) {
  lab::SweepOptions options;
  options.quiet = ctx.quiet;
  const auto members = lab::run_sweep(ctx.case_file, axes, ctx.out_dir, options);
  nlohmann::json summary;
  summary["members"] = nlohmann::json::array();
  std::string failures;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto& member = members[i];
    for (const auto& [name, value] : member.quantities) {
      ctx.quantities[fmt::format("member.{}.{}", i, name)] = value;
    }
    summary["members"].push_back({{"folder", member.folder},
                                  {"overrides", member.overrides},
                                  {"model", member.model_label},
                                  {"status", member.status()},
                                  {"error", member.error}});
    // What only this member warns of (its swept value), named by its folder.
    const auto& own = ctx.case_file.warnings();
    for (const auto& w : member.warnings) {
      if (std::find(own.begin(), own.end(), w) == own.end()) {
        ctx.warnings.push_back(fmt::format("{}: {}", member.folder, w));
      }
    }
    if (!member.error.empty()) failures += fmt::format("\n  {}: {}", member.folder, member.error);
  }
  add_sweep_aggregates(members, ctx.quantities);
  add_sweep_trends(members, axes, ctx.quantities);
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto& q = members[i].quantities;
    for (int k = 0; q.count(fmt::format("stage.{}.steps", k)) > 0; ++k) {
      const auto near = q.find(fmt::format("stage.{}.first_sf_p_in_near_p0", k));
      if (near == q.end() || near->second == 0.0) continue;
      notes.push_back(semifluidized_note(members[i].folder + " ", k,
                                         q.at(fmt::format("stage.{}.first_sf_p_in_kpa", k)),
                                         q.at(fmt::format("stage.{}.first_sf_p_cyc", k))));
    }
  }
  for (const auto& note : notes) {
    if (!ctx.quiet) fmt::print(stderr, "note: {}\n", note);
  }
  summary["notes"] = notes;
  summary["sweep"] = "sweep.csv";
  ctx.quantities["members"] = static_cast<double>(members.size());
  ctx.headline = sweep_headline(members);
  ctx.manifest.result_type = "lab_sweep";
  ctx.manifest.extra_json = summary.dump();
  if (!failures.empty()) {
    throw Error(ErrorKind::numerical,
                "sweep members failed (their partial results are kept):" + failures);
  }
}

/// The case read and validated; the lab's own warnings (material parameters outside their
/// typical range, a void ratio outside [e_min, e_max]) join the case file's (run.json).
lab::LabCase read_checked(io::CaseFile& file) {
  auto root = file.root();
  lab::LabCase lab_case = lab::read_lab_case(root);
  root.finish();
  for (const auto& warning : lab_case.warnings) file.add_warning(warning);
  return lab_case;
}

std::optional<std::vector<std::string>> lab_quantities(io::CaseFile& file) {
  const lab::LabCase lab_case = read_checked(file);
  const auto axes = lab::read_sweep(file);
  if (axes.empty()) return lab::quantity_names(lab_case);
  const auto members = lab::read_sweep_members(file, axes);
  std::vector<std::string> names{"members"};
  for (std::size_t i = 0; i < members.size(); ++i) {
    for (const auto& name : lab::quantity_names(members[i].lab_case)) {
      names.push_back(fmt::format("member.{}.{}", i, name));
    }
  }
  for (const auto& name : lab::quantity_names(members.front().lab_case)) {
    for (const char* aggregate : {"min", "max", "spread", "last_change", "trend"}) {
      names.push_back(fmt::format("sweep.{}.{}", aggregate, name));
    }
  }
  return names;
}

void run_lab(app::RunContext& ctx) {
  const lab::LabCase lab_case = read_checked(ctx.case_file);
  const auto axes = lab::read_sweep(ctx.case_file);
  if (axes.empty()) {
    run_single(ctx, lab_case);
  } else {
    run_sweep(ctx, axes);
  }
}

const app::Registrar registrar{app::CaseCommand{
    .name = "lab",
    .description =
        "Element tests (triaxial, simple shear, torsional, re-consolidation, mixed control) and "
        "sweeps",
    .result_type = "lab",
    .run = run_lab,
    .read_case = lab_quantities,
    .example_override = "stage.0.csr=0.15"}};

}  // namespace
