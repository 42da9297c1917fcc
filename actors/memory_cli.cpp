#include "actors/memory_cli.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

#include "io/memory/memory_plot.hpp"
#include "io/memory/memory_store.hpp"
#include "io/robot/robot_config.hpp"
#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin {

namespace fs = std::filesystem;
namespace mm = neural::memory;

namespace {

constexpr const char* usage =
  R"(usage: darwin memory COMMAND [--dir DIR] [OPTIONS]

DIR is the memory directory (default: $DARWIN_MEMORY_DIR, else
./darwin-memory). Every store makes a new version; nothing is overwritten.

  list                      every version: number, parent, time, episodes,
                            note; '*' marks the one in use
  show [V]                  the episodes of version V (default: in use),
                            row by row
  use V                     use version V from now on (roll back or forth)
  init [--from NAME]        seed DIR from config/memory/NAME (reach_only,
                            fuse_box; default reach_only)
  export --to D [--version V]
                            the original's files: D/WMems77N.txt,
                            D/episodes.txt, D/ThePresent.txt
  import [--connectivity F] [--episodes F] [--present F] [--note TEXT]
                            a new version from the original's files
  plot --out D [--version V] [--episode K]
                            D/episode_K.png (the sheet), D/recall_K.png (its
                            goal rows as a cue, what the dynamics recalled,
                            the stored sheet), D/connectivity.png
  make-shipped              rewrite config/memory/ (reach_only, fuse_box)
)";

std::map<std::string, std::string> options(const std::vector<std::string>& a,
                                           std::size_t first,
                                           std::vector<std::string>* rest) {
  std::map<std::string, std::string> o;
  for (std::size_t i = first; i < a.size(); ++i) {
    if (a[i].rfind("--", 0) == 0) {
      if (i + 1 >= a.size())
        throw std::invalid_argument(a[i] + " needs a value");
      o[a[i].substr(2)] = a[i + 1];
      ++i;
    } else if (rest != nullptr) {
      rest->push_back(a[i]);
    } else {
      throw std::invalid_argument("unexpected argument '" + a[i] + "'");
    }
  }
  return o;
}

int to_int(const std::string& s, const std::string& what) {
  try {
    std::size_t used = 0;
    int v = std::stoi(s, &used);
    if (used == s.size())
      return v;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument(what + " must be a number, not '" + s + "'");
}

std::string default_dir() {
  const char* env = std::getenv("DARWIN_MEMORY_DIR");
  return env != nullptr && *env != 0 ? env : "darwin-memory";
}

int version_or_current(const io::memory_store& st,
                       const std::map<std::string, std::string>& o,
                       const std::vector<std::string>& rest) {
  if (o.count("version"))
    return to_int(o.at("version"), "--version");
  if (!rest.empty())
    return to_int(rest[0], "the version");
  int v = st.current();
  if (v == 0)
    throw std::runtime_error("memory '" + st.dir()
                             + "' holds no version yet ('darwin memory "
                               "init')");
  return v;
}

std::string describe_row(const mm::sheet_row& r) {
  std::string s = mm::to_string(r.kind);
  s += ":";
  for (int c : r.payload)
    s += " " + std::to_string(c);
  return s;
}

void make_shipped() {
  auto base = fs::path(io::config_directory()) / "memory";
  struct shipped {
    const char* name;
    std::vector<std::pair<std::vector<mm::sheet_row>, std::string>> eps;
  };
  std::vector<shipped> all = {
    {"reach_only", {{mm::basic_reach("fuse"), "the basic reach schema"}}},
    {"fuse_box",
     {{mm::basic_reach("fuse"), "the basic reach schema"},
      {mm::fuse_box_assembly(), "taught: asm comf / pnp fuse stan / "
                                "align fuse stan / reward 3"}}}};
  for (const auto& s : all) {
    auto dir = base / s.name;
    fs::remove_all(dir);
    io::memory_store st(dir.string(), true);
    io::memory_snapshot snap;
    for (const auto& [rows, note] : s.eps)
      snap.episodes.push_back({mm::encode(rows), note});
    st.save(snap, std::string("shipped: ") + s.name);
    std::cout << dir.string() << ": " << snap.episodes.size() << " episodes\n";
  }
}

} // namespace

bool seed_memory(const std::string& dir, const std::string& initial) {
  io::memory_store st(dir, true);
  if (st.current() != 0)
    return false;
  auto from = (fs::path(io::config_directory()) / "memory" / initial).string();
  if (!fs::is_directory(from))
    throw std::runtime_error("no shipped memory '" + initial + "' (" + from
                             + " does not exist)");
  io::memory_store src(from);
  int v = src.current();
  st.save(src.load(v), "seeded from " + from + " version " + std::to_string(v));
  return true;
}

int memory_main(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "help" || args[0] == "--help") {
    std::cout << usage;
    return args.empty() ? 2 : 0;
  }
  const auto& cmd = args[0];
  std::vector<std::string> rest;
  auto o = options(args, 1, &rest);
  const auto dir = o.count("dir") ? o["dir"] : default_dir();
  if (cmd == "make-shipped") {
    make_shipped();
    return 0;
  }
  if (cmd == "init") {
    auto from = o.count("from") ? o["from"] : "reach_only";
    if (seed_memory(dir, from))
      std::cout << dir << ": seeded from " << from << "\n";
    else
      std::cout << dir << ": already holds version "
                << io::memory_store(dir).current() << "; left as is\n";
    return 0;
  }
  if (cmd == "import") {
    auto snap =
      io::import_original(o["connectivity"], o["episodes"], o["present"]);
    if (snap.episodes.empty() && snap.unexplained.empty())
      throw std::invalid_argument(
        "nothing to import: give --connectivity, --episodes or --present");
    io::memory_store st(dir, true);
    int v = st.save(snap, o.count("note") ? o["note"] : "imported");
    std::cout << "version " << v << ": " << snap.episodes.size()
              << " episodes, " << snap.unexplained.size()
              << " connections no episode explains\n";
    return 0;
  }
  io::memory_store st(dir);
  if (cmd == "list") {
    const int cur = st.current();
    std::printf("   version parent  created               episodes  note\n");
    for (const auto& v : st.list())
      std::printf(" %s %6d %6d  %-20s  %8zu  %s\n", v.number == cur ? "*" : " ",
                  v.number, v.parent, v.created.c_str(), v.episodes,
                  v.note.c_str());
    return 0;
  }
  if (cmd == "use") {
    if (rest.empty())
      throw std::invalid_argument("use needs a version number");
    int v = to_int(rest[0], "the version");
    st.use(v);
    std::cout << "using version " << v << "\n";
    return 0;
  }
  const int v = version_or_current(st, o, rest);
  auto snap = st.load(v);
  if (cmd == "show") {
    auto mem = io::memory_of(snap);
    std::printf("version %d: %zu episodes, T %.2f %% ones\n", v,
                snap.episodes.size(), 100 * mem.density());
    for (std::size_t k = 0; k < snap.episodes.size(); ++k) {
      const auto& e = snap.episodes[k];
      std::printf("episode %zu (%zu units) %s\n", k, e.active.size(),
                  e.note.c_str());
      try {
        for (const auto& r : mm::decode(e.active))
          std::printf("    %s\n", describe_row(r).c_str());
      } catch (const mm::sheet_error& err) {
        std::printf("    (no reading: %s)\n", err.what());
      }
    }
    return 0;
  }
  if (cmd == "export") {
    if (!o.count("to"))
      throw std::invalid_argument("export needs --to DIR");
    io::export_original(snap, o["to"]);
    std::cout << o["to"] << ": WMems77N.txt episodes.txt ThePresent.txt\n";
    return 0;
  }
  if (cmd == "plot") {
    if (!o.count("out"))
      throw std::invalid_argument("plot needs --out DIR");
    fs::create_directories(o["out"]);
    auto mem = io::memory_of(snap);
    std::size_t k =
      o.count("episode")
        ? static_cast<std::size_t>(to_int(o["episode"], "--episode"))
        : 0;
    if (k >= snap.episodes.size())
      throw std::invalid_argument("version " + std::to_string(v) + " has "
                                  + std::to_string(snap.episodes.size())
                                  + " episodes; no episode "
                                  + std::to_string(k));
    const auto& e = snap.episodes[k].active;
    auto out = fs::path(o["out"]);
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
  throw std::invalid_argument("unknown memory command '" + cmd
                              + "' (try 'darwin memory help')");
}

} // namespace darwin
