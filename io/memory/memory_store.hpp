#pragma once
/// @file
/// The episodic memory on disk: a directory of versions. Every store makes
/// a new version; the user keeps or rolls back (the manual's choice between
/// the old and the updated memory, without renaming weight files).
///
///   DIR/v000001.json   one version: its episodes (each a sparse sheet and
///                      a note), the connections no episode explains (an
///                      imported connectivity), parent, time, note, and a
///                      FNV-1a checksum of the rest
///   DIR/current        the number of the version in use
///
/// T is rebuilt from the episodes on load (clipped Hebbian storage is a
/// function of them), plus the unexplained connections. Both files are
/// written atomically, the version first: a crash at any point leaves every
/// listed version whole and `current` pointing at a whole one.
/// Also: the original system's ASCII files (import and export).

#include <string>
#include <utility>
#include <vector>

#include "neural/memory/episodic_memory.hpp"

namespace darwin::io {

struct memory_episode {
  std::vector<int> active; ///< ascending neuron indices
  std::string note;        ///< how it was learnt ("taught: asm comf", ...)
  std::string key;         ///< its store's idempotency key ("" none)
};

/// One version's content.
struct memory_snapshot {
  std::vector<memory_episode> episodes;
  std::vector<std::pair<int, int>> unexplained; ///< i < j
};

struct memory_version_info {
  int number = 0;
  int parent = 0;      ///< 0: none
  std::string created; ///< UTC, ISO 8601
  std::string note;
  std::size_t episodes = 0;
  std::size_t unexplained = 0;
  std::string damaged; ///< why the file does not load; empty when it does
};

class memory_store {
public:
  /// Opens (creating when `create`) the memory directory; throws
  /// std::runtime_error naming it when it is missing or unusable.
  explicit memory_store(std::string dir, bool create = false);

  const std::string& dir() const noexcept { return dir_; }

  /// Every version, oldest first; a version whose file does not load is
  /// listed with `damaged` saying why (only its number is known then).
  std::vector<memory_version_info> list() const;
  /// The numbers of the version files in the directory, ascending.
  std::vector<int> versions() const;
  /// The version in use, 0 when the directory holds none. Throws
  /// std::runtime_error when versions exist but `current` is missing,
  /// naming the newest whole version and the command that chooses one.
  int current() const;
  /// Reads version `v`; throws std::runtime_error naming the file when it
  /// is missing, not ours, or damaged (checksum).
  memory_snapshot load(int v) const;
  memory_version_info info(int v) const;
  /// Writes `s` as a new version (the highest number + 1) whose parent is
  /// the current one, then makes it current; returns its number.
  int save(const memory_snapshot& s, const std::string& note);
  /// Makes version `v` current (it must load).
  void use(int v);

  std::string path_of(int v) const;

private:
  std::string dir_;
};

/// Seeds memory directory `dir` (created if missing) from the shipped
/// memory `initial` (CONFIG/memory/<initial>) when it holds no version
/// file at all; returns true when it seeded. A directory holding versions
/// is never re-seeded (a missing `current` there is an error, see
/// memory_store::current).
bool seed_memory(const std::string& dir, const std::string& initial);

/// Writes the shipped memories (reach_only: the basic reach schema;
/// fuse_box: that and the taught fuse-box assembly) under `base`, each a
/// fresh versioned directory; returns a line per memory, "DIR: N
/// episodes".
std::vector<std::string> write_shipped_memories(const std::string& base);

/// The snapshot of `mem`, with each episode's note and key (by index).
memory_snapshot snapshot_of(const neural::memory::episodic_memory& mem,
                            const std::vector<std::string>& notes = {},
                            const std::vector<std::string>& keys = {});
/// The memory of a snapshot: its episodes stored in order (so every episode
/// gets the context code of its index) and the unexplained connections.
neural::memory::episodic_memory
memory_of(const memory_snapshot& s,
          const neural::memory::storage_params& storage = {});

/// The original's files: `WMems77N.txt` (1000 lines of 1000 0/1 values),
/// `episodes.txt` (one line of 1000 0/1 values per episode; the original
/// held 25) and `ThePresent.txt` (the last episode as 20 lines of 50).
void export_original(const memory_snapshot& s, const std::string& dir);

/// Reads original files; any path may be empty. The connectivity's ones
/// that the episodes do not explain are kept as unexplained connections.
/// The present experience becomes one more episode. Throws
/// std::runtime_error naming the file, line and what is wrong.
memory_snapshot import_original(const std::string& connectivity,
                                const std::string& episodes,
                                const std::string& present);

} // namespace darwin::io
