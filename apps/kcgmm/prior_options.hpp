// The EM options beyond the paper (joint limits, temporal prior), shared by
// the commands that track: one definition of their flags and help.
#pragma once

#include <kcgmm/fit.hpp>

#include <CLI/CLI.hpp>

namespace kcgmm::cli {

inline void add_prior_options(CLI::App* cmd, EmOptions& em) {
  cmd->add_option("--joint-limit-sigma", em.joint_limit_sigma,
                  "Soft joint range-of-motion limits from the model's range_deg: std. dev. (radians) of the Gaussian "
                  "tail outside a range (0: off; default M-step only)")
      ->capture_default_str();
  cmd->add_option("--temporal-sigma", em.temporal_sigma,
                  "Temporal prior: std. dev. (m) of each segment centre's move from the previous frame's estimate "
                  "(0: off; default M-step only)")
      ->capture_default_str();
}

}  // namespace kcgmm::cli
