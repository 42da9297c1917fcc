#pragma once
/// @file
/// `darwin world ...`: the simulated cell on the command line (no CAF).

#include <string>
#include <vector>

namespace darwin {

/// Runs one world subcommand; returns the process exit code.
int world_main(const std::vector<std::string>& args);

/// `darwin controller-sim ...`: the darwin-controller protocol over a
/// simulated cell, as its own process.
int controller_sim_main(const std::vector<std::string>& args);

/// `darwin calibrate ...`: camera calibration from checkerboards.
int calibrate_main(const std::vector<std::string>& args);

} // namespace darwin
