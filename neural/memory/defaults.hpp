#pragma once
/// @file
/// The memory's default sizes, in one place for the storage and recall
/// parameters (episodic_memory.hpp) and the node's configuration
/// (actors/node.hpp), without the headers of either.

namespace darwin::neural::memory {

/// Hidden context units beside the 1000 of the sheet (0: the sheet alone).
inline constexpr int default_context_units = 4000;
/// Context units each stored episode recruits (docs/memory_and_hubs.md,
/// "Context units").
inline constexpr int default_context_per_episode = 20;
/// Euler steps of a recall (the original C++ code's K).
inline constexpr int default_recall_steps = 500;

} // namespace darwin::neural::memory
