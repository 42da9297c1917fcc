/// @file
/// `darwin memory ...`: inspect, roll back, import, export and picture the
/// episodic memory directory (no CAF here).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/memory/memory_plot.hpp"
#include "io/memory/memory_store.hpp"
#include "io/robot/robot_config.hpp"
#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin::cli {

namespace fs = std::filesystem;
namespace mm = neural::memory;

namespace {

std::string default_dir() {
  const char* env = std::getenv("DARWIN_MEMORY_DIR");
  return env != nullptr && *env != 0 ? env : "darwin-memory";
}

int version_or_current(const io::memory_store& st, std::optional<int> v) {
  if (v)
    return *v;
  int cur = st.current();
  if (cur == 0)
    throw std::runtime_error("memory '" + st.dir()
                             + "' holds no version yet ('darwin memory "
                               "init')");
  return cur;
}

// A row as people read it: its units, then the word they stand for in the
// vocabulary when there is one ("action: 2 (fin)", "body state: 20 21 22
// (search_fail)").
std::string describe_row(const mm::sheet_row& r,
                         const neural::vocabulary* v = nullptr) {
  std::string s = mm::to_string(r.kind);
  s += ":";
  for (int c : r.payload)
    s += " " + std::to_string(c);
  if (v == nullptr || r.payload.empty())
    return s;
  std::string word;
  using k = mm::row_kind;
  if (r.kind == k::action || r.kind == k::sub_goal || r.kind == k::root_goal) {
    for (const auto& x : v->verbs)
      if (x.action == r.payload[0])
        word = x.word;
  } else if (r.kind == k::goal_object || r.kind == k::object_arg) {
    for (const auto& x : v->nouns)
      if (x.hub == r.payload)
        word = x.word;
  } else if (r.kind == k::body_state || r.kind == k::sub_goal_state
             || r.kind == k::goal_sub_goal_state) {
    for (const auto& x : v->body)
      if (x.units == r.payload)
        word = x.name;
  }
  return word.empty() ? s : s + " (" + word + ")";
}

/// The options every memory subcommand shares.
struct memory_flags {
  std::string dir = default_dir();
  std::optional<int> version;
  std::string from = "reach_only", to, out, note;
  std::string connectivity, episodes, present;
  std::size_t episode = 0;
};

CLI::App* sub(CLI::App* mem, const std::string& name, const std::string& what,
              memory_flags& o) {
  auto* c = mem->add_subcommand(name, what);
  c->add_option("--dir", o.dir,
                "the memory directory (default: $DARWIN_MEMORY_DIR, else "
                "./darwin-memory)")
    ->capture_default_str();
  return c;
}

void add_version(CLI::App* c, memory_flags& o, bool positional) {
  auto* v = c->add_option(positional ? "VERSION,--version" : "--version",
                          o.version, "the version (default: the one in use)");
  v->check(CLI::PositiveNumber);
}

int list(const memory_flags& o) {
  io::memory_store st(o.dir);
  int cur = 0;
  try {
    cur = st.current();
  } catch (const std::exception& e) {
    std::cerr << "warning: " << e.what() << "\n";
  }
  std::printf("   version parent  created               episodes  note\n");
  for (const auto& v : st.list())
    if (!v.damaged.empty())
      std::printf(" %s %6d      -  -                            -  DAMAGED: "
                  "%s\n",
                  v.number == cur ? "*" : " ", v.number, v.damaged.c_str());
    else
      std::printf(" %s %6d %6d  %-20s  %8zu  %s\n", v.number == cur ? "*" : " ",
                  v.number, v.parent, v.created.c_str(), v.episodes,
                  v.note.c_str());
  return 0;
}

int show(const memory_flags& o) {
  io::memory_store st(o.dir);
  const int v = version_or_current(st, o.version);
  auto snap = st.load(v);
  auto mem = io::memory_of(snap);
  // The words the units stand for, when the vocabulary loads.
  std::optional<neural::vocabulary> vocab;
  try {
    vocab = io::load_vocabulary(io::default_vocabulary_path());
  } catch (const std::exception&) {
  }
  std::printf("version %d: %zu episodes, T %.2f %% ones\n", v,
              snap.episodes.size(), 100 * mem.density());
  for (std::size_t k = 0; k < snap.episodes.size(); ++k) {
    const auto& e = snap.episodes[k];
    std::printf("episode %zu (%zu units) %s\n", k, e.active.size(),
                e.note.c_str());
    try {
      for (const auto& r : mm::decode(e.active))
        std::printf("    %s\n",
                    describe_row(r, vocab ? &*vocab : nullptr).c_str());
    } catch (const mm::sheet_error& err) {
      std::printf("    (no reading: %s)\n", err.what());
    }
  }
  return 0;
}

int plot(const memory_flags& o) {
  io::memory_store st(o.dir);
  const int v = version_or_current(st, o.version);
  auto snap = st.load(v);
  fs::create_directories(o.out);
  auto mem = io::memory_of(snap);
  const std::size_t k = o.episode;
  if (k >= snap.episodes.size())
    throw std::invalid_argument("version " + std::to_string(v) + " has "
                                + std::to_string(snap.episodes.size())
                                + " episodes; no episode " + std::to_string(k));
  const auto& e = snap.episodes[k].active;
  auto out = fs::path(o.out);
  auto ks = std::to_string(k);
  io::plot_episode(e, "episode " + ks + ": " + snap.episodes[k].note,
                   (out / ("episode_" + ks + ".png")).string());
  auto cue = mm::goal_rows(e);
  auto got = mem.recall(cue).active;
  io::plot_recall(cue, got, e,
                  "episode " + ks + " recalled from its goal rows ("
                    + std::to_string(cue.size()) + " units)",
                  (out / ("recall_" + ks + ".png")).string());
  char title[96];
  std::snprintf(title, sizeof title,
                "connectivity, version %d: %zu episodes, %.2f %% ones", v,
                snap.episodes.size(), 100 * mem.density());
  io::plot_connectivity(mem.connectivity(), title,
                        (out / "connectivity.png").string());
  std::cout << out.string() << ": episode_" << ks << ".png recall_" << ks
            << ".png connectivity.png\n";
  return 0;
}

int use(const memory_flags& f) {
  io::memory_store st(f.dir);
  st.use(*f.version);
  std::cout << "using version " << *f.version << "\n";
  return 0;
}

int init(const memory_flags& f) {
  if (io::seed_memory(f.dir, f.from))
    std::cout << f.dir << ": seeded from " << f.from << "\n";
  else
    std::cout << f.dir << ": already holds version "
              << io::memory_store(f.dir).current() << "; left as is\n";
  return 0;
}

int export_original(const memory_flags& f) {
  io::memory_store st(f.dir);
  io::export_original(st.load(version_or_current(st, f.version)), f.to);
  std::cout << f.to << ": WMems77N.txt episodes.txt ThePresent.txt\n";
  return 0;
}

int import_original(const memory_flags& f) {
  if (f.connectivity.empty() && f.episodes.empty() && f.present.empty())
    throw usage_error(
      "nothing to import: give --connectivity, --episodes or --present");
  auto snap = io::import_original(f.connectivity, f.episodes, f.present);
  io::memory_store st(f.dir, true);
  int v = st.save(snap, f.note.empty() ? "imported" : f.note);
  std::cout << "version " << v << ": " << snap.episodes.size() << " episodes, "
            << snap.unexplained.size() << " connections no episode explains\n";
  return 0;
}

int make_shipped(const memory_flags& f) {
  for (const auto& line : io::write_shipped_memories(f.to))
    std::cout << line << "\n";
  return 0;
}

} // namespace

void add_memory(CLI::App& app, action& act) {
  auto o = std::make_shared<memory_flags>();
  auto* mem = app.add_subcommand(
    "memory", "The episodic memory's versions: every store makes a new "
              "version; nothing is overwritten.");
  mem->require_subcommand(1);
  auto set = [&act, o](CLI::App* c, int (*f)(const memory_flags&)) {
    c->callback([&act, o, f] { act = [o, f] { return f(*o); }; });
  };

  set(sub(mem, "list",
          "Every version: number, parent, time, episodes, "
          "note; '*' marks the one in use, damaged files are "
          "listed as such.",
          *o),
      list);

  auto* c = sub(mem, "show", "The episodes of a version, row by row.", *o);
  add_version(c, *o, true);
  set(c, show);

  c = sub(mem, "use", "Use a version from now on (roll back or forth).", *o);
  c->add_option("VERSION", o->version, "the version")
    ->required()
    ->check(CLI::PositiveNumber);
  set(c, use);

  c = sub(mem, "init",
          "Seed the directory from a shipped memory (when it "
          "holds no version).",
          *o);
  c->add_option("--from", o->from,
                "a shipped memory in config/memory (reach_only, fuse_box)")
    ->capture_default_str();
  set(c, init);

  c = sub(mem, "export",
          "The original's files: D/WMems77N.txt, "
          "D/episodes.txt, D/ThePresent.txt.",
          *o);
  c->add_option("--to", o->to, "the directory to write")->required();
  add_version(c, *o, false);
  set(c, export_original);

  c = sub(mem, "import", "A new version from the original's files.", *o);
  c->add_option("--connectivity", o->connectivity, "WMems77N.txt");
  c->add_option("--episodes", o->episodes, "episodes.txt");
  c->add_option("--present", o->present, "ThePresent.txt");
  c->add_option("--note", o->note, "the new version's note");
  set(c, import_original);

  c = sub(mem, "plot",
          "Pictures: D/episode_K.png (the sheet), "
          "D/recall_K.png (its goal rows as a cue, what the "
          "dynamics recalled, the stored sheet), "
          "D/connectivity.png.",
          *o);
  c->add_option("--out", o->out, "the directory to write")->required();
  add_version(c, *o, false);
  c->add_option("--episode", o->episode, "the episode K")
    ->capture_default_str();
  set(c, plot);

  c = mem->add_subcommand("make-shipped",
                          "Rewrite the shipped memories (reach_only, "
                          "fuse_box) into DIR.");
  c->add_option("--to", o->to,
                "the directory to write them into (e.g. config/memory of a "
                "source tree)")
    ->required();
  set(c, make_shipped);
}

} // namespace darwin::cli
