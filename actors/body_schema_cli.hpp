#pragma once
/// @file
/// `darwin body-schema ...`: learn a robot's body schema (no CAF here).

#include <string>
#include <vector>

namespace darwin {

/// Runs one body-schema subcommand; returns the process exit code.
int body_schema_main(const std::vector<std::string>& args);

} // namespace darwin
