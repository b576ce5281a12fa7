#pragma once
// The completeness flags that tenax slam and tenax map grade share (docs/TERMINATION.md).

#include <string>

#include <CLI/CLI.hpp>

#include "tenax/termination/completeness.h"

namespace tenax::app {

struct CompletenessFlags {
  double cell_size = 1.0;
  double cell_margin = DistributionOptions{}.cell_margin;
  double stable_s = 60.0;
  std::string statistic = "linear", samples = "directions", eq4 = "lower_side";
  // The flags as added: only those given on the command line override a config file's values.
  CLI::Option *cell_size_flag = nullptr, *cell_margin_flag = nullptr, *stable_s_flag = nullptr,
              *statistic_flag = nullptr, *samples_flag = nullptr, *eq4_flag = nullptr;
};

void AddCompletenessFlags(CLI::App* cmd, CompletenessFlags* flags);
// The flags given over `options` (the literal Eq. 4 also sets its one-sigma band).
void ApplyCompletenessFlags(const CompletenessFlags& flags, CompletenessOptions* options);

}  // namespace tenax::app
