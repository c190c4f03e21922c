#include "lab/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace liquefy::lab {

CycleMetrics::CycleMetrics(MetricsOptions options, double p0)
    : options_(std::move(options)), p0_(p0) {
  metrics_.options = options_;
  metrics_.cycles_to_amplitude.assign(options_.amplitude_criteria.size(), std::nullopt);
  metrics_.cycles_to_double_amplitude.assign(options_.double_amplitude_criteria.size(),
                                             std::nullopt);
  metrics_.cycles_to_gamma_sf.assign(options_.gamma_sf_criteria.size(), std::nullopt);
  metrics_.min_p = std::numeric_limits<double>::infinity();
}

void CycleMetrics::add(const MetricSample& sample) {
  if (!half_open_) {
    half_open_ = true;
    half_max_abs_ = 0.0;
    half_gamma_sf_ = 0.0;
    half_min_ = sample.strain;
    half_max_ = sample.strain;
    half_max_l_ = sample.l;
    half_max_ru_ = sample.ru;
  }
  const double magnitude = std::abs(sample.strain);
  half_max_abs_ = std::max(half_max_abs_, magnitude);
  half_min_ = std::min(half_min_, sample.strain);
  half_max_ = std::max(half_max_, sample.strain);
  if (sample.p < options_.p_th) half_gamma_sf_ += std::abs(sample.gamma - previous_gamma_);
  previous_gamma_ = sample.gamma;
  half_max_l_ = std::max(half_max_l_, sample.l);
  half_max_ru_ = std::max(half_max_ru_, sample.ru);

  for (std::size_t i = 0; i < options_.amplitude_criteria.size(); ++i) {
    if (!metrics_.cycles_to_amplitude[i] && magnitude >= options_.amplitude_criteria[i]) {
      metrics_.cycles_to_amplitude[i] = cycles();
    }
  }
  const double double_amplitude = running_double_amplitude();
  for (std::size_t i = 0; i < options_.double_amplitude_criteria.size(); ++i) {
    if (!metrics_.cycles_to_double_amplitude[i] &&
        double_amplitude >= options_.double_amplitude_criteria[i]) {
      metrics_.cycles_to_double_amplitude[i] = cycles();
    }
  }
  for (std::size_t i = 0; i < options_.gamma_sf_criteria.size(); ++i) {
    if (!metrics_.cycles_to_gamma_sf[i] && half_gamma_sf_ >= options_.gamma_sf_criteria[i]) {
      metrics_.cycles_to_gamma_sf[i] = cycles();
    }
  }
  if (!metrics_.liquefaction_step &&
      (sample.ru >= options_.ru_threshold || sample.p <= options_.p_ratio_threshold * p0_ ||
       sample.p <= options_.p_floor * (1.0 + 1e-9))) {
    metrics_.liquefaction_step = sample.step;
    metrics_.cycles_to_liquefaction = cycles();
  }
  metrics_.final_l = sample.l;
  metrics_.final_ru = sample.ru;
  metrics_.max_ru = any_sample_ ? std::max(metrics_.max_ru, sample.ru) : sample.ru;
  metrics_.min_p = std::min(metrics_.min_p, sample.p);
  metrics_.max_abs_strain = std::max(metrics_.max_abs_strain, magnitude);
  ++metrics_.steps;
  last_step_ = sample.step;
  any_sample_ = true;
}

double CycleMetrics::running_double_amplitude() const {
  if (!half_open_) {
    return has_previous_half_ ? previous_half_max_ - previous_half_min_ : 0.0;
  }
  if (!has_previous_half_) return half_max_ - half_min_;
  return std::max(half_max_, previous_half_max_) - std::min(half_min_, previous_half_min_);
}

void CycleMetrics::mark_stop() {
  if (!metrics_.stop_half_cycle) metrics_.stop_half_cycle = completed_half_cycles_;
}

void CycleMetrics::semifluidized_entry(const SemifluidizedEntry& entry) {
  if (!metrics_.first_semifluidized) metrics_.first_semifluidized = entry;
}

void CycleMetrics::close_half_cycle() {
  metrics_.amplitude_per_half_cycle.push_back(half_max_abs_);
  metrics_.gamma_sf_per_half_cycle.push_back(half_gamma_sf_);
  metrics_.l_per_half_cycle.push_back(half_max_l_);
  metrics_.max_ru_per_half_cycle.push_back(half_max_ru_);
  metrics_.min_strain_per_half_cycle.push_back(half_min_);
  metrics_.max_strain_per_half_cycle.push_back(half_max_);
  previous_half_min_ = half_min_;
  previous_half_max_ = half_max_;
  has_previous_half_ = true;
  half_open_ = false;
}

void CycleMetrics::reversal() {
  if (!half_open_) return;  // a reversal without a step in between is no half-cycle
  metrics_.reversal_steps.push_back(last_step_);
  close_half_cycle();
  ++completed_half_cycles_;
}

StageMetrics CycleMetrics::finish(std::string end_reason) {
  if (half_open_) close_half_cycle();
  // A cycle is complete only when both of its half-cycles ended in a reversal.
  const auto completed = static_cast<std::size_t>(completed_half_cycles_);
  for (std::size_t j = 0; j + 2 <= completed; j += 2) {
    const double high =
        std::max(metrics_.max_strain_per_half_cycle[j], metrics_.max_strain_per_half_cycle[j + 1]);
    const double low =
        std::min(metrics_.min_strain_per_half_cycle[j], metrics_.min_strain_per_half_cycle[j + 1]);
    metrics_.double_amplitude_per_cycle.push_back(high - low);
  }
  metrics_.half_cycles = completed_half_cycles_;
  if (!any_sample_) metrics_.min_p = p0_;
  metrics_.end_reason = std::move(end_reason);
  return metrics_;
}

}  // namespace liquefy::lab
