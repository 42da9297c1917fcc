#pragma once
/// @file
/// `darwin memory ...`: inspect, roll back, import, export and picture the
/// episodic memory directory (no CAF here).

#include <string>
#include <vector>

namespace darwin {

/// Runs one memory subcommand; returns the process exit code.
int memory_main(const std::vector<std::string>& args);

/// Seeds memory directory `dir` from the shipped memory `initial`
/// (config/memory/<initial>) unless it already holds a version; returns
/// true when it seeded.
bool seed_memory(const std::string& dir, const std::string& initial);

} // namespace darwin
