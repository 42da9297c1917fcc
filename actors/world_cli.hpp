#pragma once
/// @file
/// `darwin world ...`: the simulated cell on the command line (no CAF).

#include <string>
#include <vector>

namespace darwin {

/// Runs one world subcommand; returns the process exit code.
int world_main(const std::vector<std::string>& args);

/// `darwin calibrate ...`: camera calibration from checkerboards.
int calibrate_main(const std::vector<std::string>& args);

} // namespace darwin
