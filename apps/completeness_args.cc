#include "completeness_args.h"

namespace tenax::app {

void AddCompletenessFlags(CLI::App* cmd, CompletenessFlags* f) {
  cmd->add_option("--cell-size", f->cell_size, "completeness grid cell, metres (map units if not metric)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--completeness-stable-s", f->stable_s,
                  "complete only once no completeness cell has gained its first keyframe for this long (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--heading-statistic", f->statistic,
                  "completeness heading statistics: linear (the paper's) or circular")
      ->check(CLI::IsMember({"linear", "circular"}))
      ->capture_default_str();
  cmd->add_option("--heading-samples", f->samples,
                  "what a cell's heading statistics count: directions (each direction at Table 2's interval once) or "
                  "keyframes (every keyframe's heading, the paper's literal reading)")
      ->check(CLI::IsMember({"directions", "keyframes"}))
      ->capture_default_str();
  cmd->add_option("--eq4-rule", f->eq4,
                  "completeness Eq. 4: lower_side (no cell lags, default) or two_sided (the paper's, 1 sigma)")
      ->check(CLI::IsMember({"lower_side", "two_sided"}))
      ->capture_default_str();
}

void ApplyCompletenessFlags(const CompletenessFlags& f, CompletenessOptions* o) {
  o->min_stable_s = f.stable_s;
  DistributionOptions& d = o->distribution;
  d.cell_size = f.cell_size;
  d.statistic = f.statistic == "circular" ? HeadingStatistic::kCircular : HeadingStatistic::kLinear;
  d.samples = f.samples == "keyframes" ? HeadingSamples::kKeyframes : HeadingSamples::kDirections;
  if (f.eq4 == "two_sided") {
    d.rule = Eq4Rule::kTwoSided;
    d.band_sigmas = 1.0;
  }
}

}  // namespace tenax::app
