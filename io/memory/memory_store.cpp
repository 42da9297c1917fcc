#include "io/memory/memory_store.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"
#include "io/robot/robot_config.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin::io {

namespace fs = std::filesystem;
using json = nlohmann::json;
namespace mm = neural::memory;

namespace {

constexpr const char* format_name = "darwin-memory";
constexpr int format_version = 1;

std::string utc_now() {
  auto t =
    std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void check_sheet(const std::vector<int>& active, const std::string& where) {
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (active[i] < 0 || active[i] >= mm::neurons)
      throw std::runtime_error(where + ": neuron " + std::to_string(active[i])
                               + " is not on the 20x50 sheet");
    if (i > 0 && active[i] <= active[i - 1])
      throw std::runtime_error(where + ": neurons are not ascending");
  }
}

json parse_checked(const std::string& path) {
  auto text = read_file(path);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error("memory version '" + path
                             + "' is corrupt: not valid JSON (" + e.what()
                             + ")");
  }
  if (!doc.is_object() || doc.value("format", "") != format_name)
    throw std::runtime_error("'" + path + "' is not a darwin memory version");
  if (doc.value("format_version", 0) != format_version)
    throw std::runtime_error("'" + path + "' has format version "
                             + std::to_string(doc.value("format_version", 0))
                             + "; this darwin reads "
                             + std::to_string(format_version));
  auto stored = doc.value("checksum", "");
  doc.erase("checksum");
  if (stored != std::string("fnv1a64:") + fnv1a64_hex(doc.dump()))
    throw std::runtime_error("memory version '" + path
                             + "' is corrupt: checksum mismatch");
  return doc;
}

memory_version_info info_of(const json& doc) {
  memory_version_info v;
  v.number = doc.at("number").get<int>();
  v.parent = doc.value("parent", 0);
  v.created = doc.value("created", "");
  v.note = doc.value("note", "");
  v.episodes = doc.at("episodes").size();
  v.unexplained = doc.value("unexplained", json::array()).size();
  return v;
}

std::vector<int> versions_in(const std::string& dir) {
  std::vector<int> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    auto name = e.path().filename().string();
    if (name.size() == 12 && name[0] == 'v' && name.substr(7) == ".json"
        && std::all_of(name.begin() + 1, name.begin() + 7, ::isdigit))
      out.push_back(std::stoi(name.substr(1, 6)));
  }
  std::sort(out.begin(), out.end());
  return out;
}

} // namespace

memory_store::memory_store(std::string dir, bool create)
  : dir_(std::move(dir)) {
  std::error_code ec;
  if (create)
    fs::create_directories(dir_, ec);
  if (!fs::is_directory(dir_))
    throw std::runtime_error("memory directory '" + dir_ + "' "
                             + (create ? "cannot be created" : "does not exist")
                             + (ec ? ": " + ec.message() : std::string{}));
}

std::string memory_store::path_of(int v) const {
  char name[16];
  std::snprintf(name, sizeof name, "v%06d.json", v);
  return (fs::path(dir_) / name).string();
}

std::vector<int> memory_store::versions() const {
  return versions_in(dir_);
}

std::vector<memory_version_info> memory_store::list() const {
  std::vector<memory_version_info> out;
  for (int v : versions_in(dir_)) {
    try {
      out.push_back(info(v));
    } catch (const std::exception& e) {
      memory_version_info bad;
      bad.number = v;
      bad.damaged = e.what();
      out.push_back(std::move(bad));
    }
  }
  return out;
}

memory_version_info memory_store::info(int v) const {
  return info_of(parse_checked(path_of(v)));
}

int memory_store::current() const {
  auto path = (fs::path(dir_) / "current").string();
  if (!fs::exists(path)) {
    auto all = versions_in(dir_);
    if (all.empty())
      return 0;
    int whole = 0;
    for (auto it = all.rbegin(); it != all.rend() && whole == 0; ++it)
      try {
        parse_checked(path_of(*it));
        whole = *it;
      } catch (const std::exception&) {
      }
    std::string msg = "memory '" + dir_ + "' holds versions "
                      + std::to_string(all.front()) + "-"
                      + std::to_string(all.back())
                      + " but no 'current' file saying which is in use; ";
    if (whole == 0)
      throw std::runtime_error(msg + "none of them loads");
    throw std::runtime_error(msg + "the newest whole version is "
                             + std::to_string(whole) + ": choose one with "
                             + "'darwin memory use " + std::to_string(whole)
                             + " --dir " + dir_ + "'");
  }
  auto text = read_file(path);
  try {
    std::size_t used = 0;
    int v = std::stoi(text, &used);
    if (v < 1 || text.find_first_not_of(" \n", used) != std::string::npos)
      throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw std::runtime_error("'" + path + "' does not hold a version number: '"
                             + text.substr(0, 40) + "'");
  }
}

memory_snapshot memory_store::load(int v) const {
  auto path = path_of(v);
  if (!fs::exists(path))
    throw std::runtime_error("memory '" + dir_ + "' has no version "
                             + std::to_string(v));
  auto doc = parse_checked(path);
  memory_snapshot s;
  try {
    for (const auto& e : doc.at("episodes")) {
      memory_episode ep;
      ep.active = e.at("active").get<std::vector<int>>();
      ep.note = e.value("note", "");
      ep.key = e.value("key", "");
      check_sheet(ep.active,
                  path + ": episode " + std::to_string(s.episodes.size()));
      s.episodes.push_back(std::move(ep));
    }
    for (const auto& p : doc.value("unexplained", json::array())) {
      auto [i, j] = p.get<std::pair<int, int>>();
      if (i < 0 || j >= mm::neurons || i >= j)
        throw std::runtime_error("bad connection " + p.dump());
      s.unexplained.emplace_back(i, j);
    }
  } catch (const json::exception& e) {
    throw std::runtime_error("memory version '" + path
                             + "' is malformed: " + e.what());
  }
  return s;
}

int memory_store::save(const memory_snapshot& s, const std::string& note) {
  // A writer killed in the middle leaves its temporary file behind (never a
  // damaged version): clear those of processes that are gone.
  for (const auto& e : fs::directory_iterator(dir_)) {
    auto name = e.path().filename().string();
    auto at = name.rfind(".tmp.");
    if (at == std::string::npos)
      continue;
    try {
      int pid = std::stoi(name.substr(at + 5));
      if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH)
        fs::remove(e.path());
    } catch (const std::exception&) {
    }
  }
  auto all = versions_in(dir_);
  const int number = all.empty() ? 1 : all.back() + 1;
  json doc;
  doc["format"] = format_name;
  doc["format_version"] = format_version;
  doc["number"] = number;
  doc["parent"] = current();
  doc["created"] = utc_now();
  doc["note"] = note;
  json eps = json::array();
  for (std::size_t k = 0; k < s.episodes.size(); ++k) {
    check_sheet(s.episodes[k].active, "episode " + std::to_string(k));
    json one = {{"active", s.episodes[k].active}, {"note", s.episodes[k].note}};
    if (!s.episodes[k].key.empty())
      one["key"] = s.episodes[k].key;
    eps.push_back(std::move(one));
  }
  doc["episodes"] = std::move(eps);
  doc["unexplained"] = s.unexplained;
  doc["checksum"] = std::string("fnv1a64:") + fnv1a64_hex(doc.dump());
  write_file_atomically(path_of(number), doc.dump(1) + "\n");
  write_file_atomically((fs::path(dir_) / "current").string(),
                        std::to_string(number) + "\n");
  return number;
}

void memory_store::use(int v) {
  load(v); // must be whole
  write_file_atomically((fs::path(dir_) / "current").string(),
                        std::to_string(v) + "\n");
}

bool seed_memory(const std::string& dir, const std::string& initial) {
  memory_store st(dir, true);
  if (!st.versions().empty()) {
    st.current(); // throws when `current` is missing
    return false;
  }
  auto from = (fs::path(config_directory()) / "memory" / initial).string();
  if (!fs::is_directory(from))
    throw std::runtime_error("no shipped memory '" + initial + "' (" + from
                             + " does not exist)");
  memory_store src(from);
  int v = src.current();
  st.save(src.load(v), "seeded from " + from + " version " + std::to_string(v));
  return true;
}

memory_snapshot snapshot_of(const mm::episodic_memory& mem,
                            const std::vector<std::string>& notes,
                            const std::vector<std::string>& keys) {
  memory_snapshot s;
  const auto& eps = mem.episodes();
  for (std::size_t k = 0; k < eps.size(); ++k)
    s.episodes.push_back({eps[k], k < notes.size() ? notes[k] : "",
                          k < keys.size() ? keys[k] : ""});
  s.unexplained = mem.unexplained();
  return s;
}

mm::episodic_memory memory_of(const memory_snapshot& s,
                              const mm::storage_params& storage) {
  mm::episodic_memory mem(storage);
  for (const auto& e : s.episodes)
    mem.store(e.active);
  for (auto [i, j] : s.unexplained)
    mem.connect(i, j);
  return mem;
}

void export_original(const memory_snapshot& s, const std::string& dir) {
  fs::create_directories(dir);
  auto mem = memory_of(s);
  const auto& T = mem.connectivity();
  std::string out;
  out.reserve(2 * mm::neurons * mm::neurons);
  for (int i = 0; i < mm::neurons; ++i) {
    for (int j = 0; j < mm::neurons; ++j) {
      out += T(i, j) != 0.0f ? '1' : '0';
      out += j + 1 < mm::neurons ? ' ' : '\n';
    }
  }
  write_file_atomically((fs::path(dir) / "WMems77N.txt").string(), out);
  out.clear();
  for (const auto& e : s.episodes) {
    std::vector<char> row(mm::neurons, '0');
    for (int n : e.active)
      row[static_cast<std::size_t>(n)] = '1';
    for (int j = 0; j < mm::neurons; ++j) {
      out += row[static_cast<std::size_t>(j)];
      out += j + 1 < mm::neurons ? ' ' : '\n';
    }
  }
  write_file_atomically((fs::path(dir) / "episodes.txt").string(), out);
  out.clear();
  std::vector<char> sheet(mm::neurons, '0');
  if (!s.episodes.empty())
    for (int n : s.episodes.back().active)
      sheet[static_cast<std::size_t>(n)] = '1';
  for (int r = 0; r < mm::rows; ++r)
    for (int c = 0; c < mm::cols; ++c) {
      out += sheet[static_cast<std::size_t>(r * mm::cols + c)];
      out += c + 1 < mm::cols ? ' ' : '\n';
    }
  write_file_atomically((fs::path(dir) / "ThePresent.txt").string(), out);
}

namespace {

// Rows of whitespace-separated 0/1 values, `width` per row.
std::vector<std::vector<int>> read_bits(const std::string& path, int width,
                                        int max_rows) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read '" + path
                             + "': " + std::strerror(errno));
  std::vector<std::vector<int>> rows;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    std::istringstream ls(line);
    std::vector<int> ones;
    std::string tok;
    int col = 0;
    while (ls >> tok) {
      double v;
      try {
        v = std::stod(tok);
      } catch (const std::exception&) {
        throw std::runtime_error("'" + path + "' line " + std::to_string(number)
                                 + ": '" + tok + "' is not a number");
      }
      if (v != 0 && v != 1)
        throw std::runtime_error("'" + path + "' line " + std::to_string(number)
                                 + ": " + tok + " is neither 0 nor 1");
      if (v == 1)
        ones.push_back(col);
      ++col;
    }
    if (col != width)
      throw std::runtime_error("'" + path + "' line " + std::to_string(number)
                               + ": " + std::to_string(col)
                               + " values, expected " + std::to_string(width));
    rows.push_back(std::move(ones));
    if (static_cast<int>(rows.size()) > max_rows)
      throw std::runtime_error("'" + path + "' has more than "
                               + std::to_string(max_rows) + " rows");
  }
  return rows;
}

} // namespace

memory_snapshot import_original(const std::string& connectivity,
                                const std::string& episodes,
                                const std::string& present) {
  memory_snapshot s;
  if (!episodes.empty())
    for (auto& ones : read_bits(episodes, mm::neurons, 100000))
      if (!ones.empty())
        s.episodes.push_back({std::move(ones), "imported: " + episodes, {}});
  if (!present.empty()) {
    auto rows = read_bits(present, mm::cols, mm::rows);
    memory_episode e{{}, "imported: " + present, {}};
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (int c : rows[r])
        e.active.push_back(static_cast<int>(r) * mm::cols + c);
    if (!e.active.empty())
      s.episodes.push_back(std::move(e));
  }
  if (!connectivity.empty()) {
    auto rows = read_bits(connectivity, mm::neurons, mm::neurons);
    if (rows.size() != static_cast<std::size_t>(mm::neurons))
      throw std::runtime_error("'" + connectivity + "' has "
                               + std::to_string(rows.size())
                               + " rows, expected 1000");
    auto mem = memory_of(s);
    const auto& T = mem.connectivity();
    for (int i = 0; i < mm::neurons; ++i)
      for (int j : rows[static_cast<std::size_t>(i)])
        if (i != j && T(i, j) == 0.0f)
          mem.connect(i, j);
    s.unexplained = mem.unexplained();
  }
  return s;
}

std::vector<std::string> write_shipped_memories(const std::string& base) {
  namespace mm = neural::memory;
  struct shipped {
    const char* name;
    std::vector<std::pair<std::vector<mm::sheet_row>, std::string>> eps;
  };
  const std::vector<shipped> all = {
    {"reach_only", {{mm::basic_reach("fuse"), "the basic reach schema"}}},
    {"fuse_box",
     {{mm::basic_reach("fuse"), "the basic reach schema"},
      {mm::fuse_box_assembly(), "taught: asm comf / pnp fuse stan / "
                                "align fuse stan / reward 3"}}}};
  std::vector<std::string> said;
  for (const auto& s : all) {
    const auto dir = std::filesystem::path{base} / s.name;
    std::filesystem::remove_all(dir);
    memory_store st(dir.string(), true);
    memory_snapshot snap;
    for (const auto& [rows, note] : s.eps)
      snap.episodes.push_back({mm::encode(rows), note, {}});
    st.save(snap, std::string("shipped: ") + s.name);
    said.push_back(dir.string() + ": " + std::to_string(snap.episodes.size())
                   + " episodes");
  }
  return said;
}

} // namespace darwin::io
