#include "completeness_args.h"

namespace tenax::app {

void AddCompletenessFlags(CLI::App* cmd, CompletenessFlags* f) {
  f->cell_size_flag =
      cmd->add_option("--cell-size", f->cell_size, "completeness grid cell, metres (map units if not metric)")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
  f->cell_margin_flag =
      cmd->add_option("--cell-margin", f->cell_margin,
                      "a keyframe's heading also counts for the completeness cells within this distance of it (0: its "
                      "own cell only, the paper)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
  f->stable_s_flag =
      cmd->add_option("--completeness-stable-s", f->stable_s,
                      "complete only once no completeness cell has gained its first keyframe for this long (0: off)")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
  f->statistic_flag = cmd->add_option("--heading-statistic", f->statistic,
                                      "completeness heading statistics: linear (the paper's) or circular")
                          ->check(CLI::IsMember({"linear", "circular"}))
                          ->capture_default_str();
  f->samples_flag =
      cmd->add_option(
             "--heading-samples", f->samples,
             "what a cell's heading statistics count: directions (each direction at Table 2's interval once) or "
             "keyframes (every keyframe's heading, the paper's literal reading)")
          ->check(CLI::IsMember({"directions", "keyframes"}))
          ->capture_default_str();
  f->eq4_flag =
      cmd->add_option("--eq4-rule", f->eq4,
                      "completeness Eq. 4: lower_side (no cell lags, default) or two_sided (the paper's, 1 sigma)")
          ->check(CLI::IsMember({"lower_side", "two_sided"}))
          ->capture_default_str();
}

void ApplyCompletenessFlags(const CompletenessFlags& f, CompletenessOptions* o) {
  auto given = [](const CLI::Option* flag) { return flag && flag->count() > 0; };
  DistributionOptions& d = o->distribution;
  if (given(f.stable_s_flag)) o->min_stable_s = f.stable_s;
  if (given(f.cell_size_flag)) d.cell_size = f.cell_size;
  if (given(f.cell_margin_flag)) d.cell_margin = f.cell_margin;
  // CLI's IsMember checks have admitted only the words the parsers know.
  if (given(f.statistic_flag)) d.statistic = *ParseHeadingStatistic(f.statistic);
  if (given(f.samples_flag)) d.samples = *ParseHeadingSamples(f.samples);
  if (given(f.eq4_flag)) {
    d.rule = *ParseEq4Rule(f.eq4);
    if (d.rule == Eq4Rule::kTwoSided) d.band_sigmas = 1.0;  // the paper's band
  }
}

}  // namespace tenax::app
