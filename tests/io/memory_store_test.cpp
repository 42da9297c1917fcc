#include <filesystem>
#include <fstream>
#include <signal.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <sys/wait.h>

#include "io/files/atomic_file.hpp"
#include "io/memory/memory_store.hpp"
#include "neural/memory/synthetic.hpp"

using namespace darwin;
namespace fs = std::filesystem;
namespace mm = neural::memory;

namespace {

struct temp_dir {
  fs::path path;
  temp_dir() {
    path = fs::temp_directory_path()
           / ("darwin_memory_test_" + std::to_string(::getpid()) + "_"
              + std::to_string(counter()++));
    fs::remove_all(path);
  }
  ~temp_dir() { fs::remove_all(path); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

std::vector<std::vector<int>> sheets(int n, unsigned seed = 3) {
  mm::synthetic_world w(seed);
  std::vector<std::vector<int>> out;
  for (auto& e : w.episodes(n))
    out.push_back(mm::encode(e));
  return out;
}

io::memory_snapshot first(const std::vector<std::vector<int>>& all,
                          std::size_t n) {
  io::memory_snapshot s;
  for (std::size_t k = 0; k < n; ++k)
    s.episodes.push_back({all[k], "episode " + std::to_string(k), {}});
  return s;
}

/// A store holding versions 1-3 (1, 2 and 3 episodes).
io::memory_store three_versions(const temp_dir& d) {
  io::memory_store store(d.path.string(), true);
  auto all = sheets(3);
  for (std::size_t n = 1; n <= 3; ++n)
    store.save(first(all, n), "v" + std::to_string(n));
  return store;
}

} // namespace

SCENARIO("every store makes a version the user can keep or roll back",
         "[io][memory]") {
  temp_dir d;
  io::memory_store store(d.path.string(), true);
  auto all = sheets(3);
  CHECK(store.current() == 0);
  CHECK(store.save(first(all, 1), "one schema") == 1);
  CHECK(store.save(first(all, 2), "learnt: rea fuse") == 2);
  CHECK(store.current() == 2);
  auto versions = store.list();
  REQUIRE(versions.size() == 2);
  CHECK(versions[1].parent == 1);
  CHECK(versions[1].note == "learnt: rea fuse");
  CHECK(versions[1].episodes == 2);
  store.use(1);
  CHECK(store.current() == 1);
  auto back = store.load(1);
  REQUIRE(back.episodes.size() == 1);
  CHECK(back.episodes[0].active == all[0]);
  CHECK(back.episodes[0].note == "episode 0");
  // A store after a roll-back branches from the version in use.
  CHECK(store.save(first(all, 3), "again") == 3);
  CHECK(store.info(3).parent == 1);
  CHECK_THROWS_WITH(store.load(9), Catch::Contains("no version 9"));
  CHECK_THROWS_WITH(store.use(9), Catch::Contains("no version 9"));
}

TEST_CASE("a damaged version is refused by name", "[io][memory]") {
  temp_dir d;
  io::memory_store store(d.path.string(), true);
  store.save(first(sheets(2), 2), "two");
  auto path = store.path_of(1);
  auto text = io::read_file(path);
  auto at = text.find("\"note\": \"two\"");
  REQUIRE(at != std::string::npos);
  text.replace(at, 13, "\"note\": \"tw0\"");
  std::ofstream(path) << text;
  CHECK_THROWS_WITH(store.load(1), Catch::Contains("checksum mismatch")
                                     && Catch::Contains(path));
  std::ofstream(path) << text.substr(0, text.size() / 2);
  CHECK_THROWS_WITH(store.load(1), Catch::Contains("not valid JSON"));
  std::ofstream((d.path / "current").string()) << "seven";
  CHECK_THROWS_WITH(store.current(), Catch::Contains("version number"));
  CHECK_THROWS_WITH(io::memory_store((d.path / "missing").string()),
                    Catch::Contains("does not exist"));
}

TEST_CASE("a directory of versions without 'current' is refused, never "
          "re-seeded",
          "[io][memory]") {
  temp_dir d;
  auto store = three_versions(d);
  fs::remove(d.path / "current");
  // The newest whole version is named, with the command that chooses it;
  // a damaged newest one is passed over.
  CHECK_THROWS_WITH(store.current(),
                    Catch::Contains("holds versions 1-3")
                      && Catch::Contains("newest whole version is 3")
                      && Catch::Contains("darwin memory use 3"));
  std::ofstream(store.path_of(3)) << "{";
  CHECK_THROWS_WITH(store.current(),
                    Catch::Contains("newest whole version is 2"));
  // Seeding a directory that holds versions: the same error, no version 4.
  CHECK_THROWS_WITH(io::seed_memory(d.path.string(), "fuse_box"),
                    Catch::Contains("newest whole version is 2"));
  CHECK(store.versions() == std::vector<int>{1, 2, 3});
  CHECK_FALSE(fs::exists(d.path / "current"));
  // An empty directory is seeded.
  temp_dir e;
  CHECK(io::seed_memory(e.path.string(), "fuse_box"));
  CHECK(io::memory_store(e.path.string()).current() == 1);
  CHECK_FALSE(io::seed_memory(e.path.string(), "fuse_box"));
}

TEST_CASE("a damaged old version is listed as damaged, the rest as they are",
          "[io][memory]") {
  temp_dir d;
  auto store = three_versions(d);
  std::ofstream(store.path_of(1)) << "not json";
  auto list = store.list();
  REQUIRE(list.size() == 3);
  CHECK(list[0].number == 1);
  CHECK_THAT(list[0].damaged, Catch::Contains(store.path_of(1)));
  CHECK(list[1].damaged.empty());
  CHECK(list[2].episodes == 3);
  CHECK(store.current() == 3);
}

SCENARIO("a kill -9 in the middle of saves leaves the versions whole",
         "[io][memory]") {
  auto all = sheets(240);
  for (int delay_ms : {15, 40, 90}) {
    temp_dir d;
    {
      io::memory_store store(d.path.string(), true);
      store.save(first(all, 1), "seed");
    }
    pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      // Save ever larger versions until killed.
      io::memory_store store(d.path.string());
      for (std::size_t n = 2;; n = n % 239 + 2)
        store.save(first(all, n), std::to_string(n));
    }
    ::usleep(static_cast<useconds_t>(delay_ms) * 1000);
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    io::memory_store store(d.path.string());
    auto versions = store.list(); // throws if any listed version is damaged
    INFO("killed after " << delay_ms << " ms, " << versions.size()
                         << " versions");
    REQUIRE(!versions.empty());
    for (const auto& v : versions) {
      auto s = store.load(v.number);
      REQUIRE(!s.episodes.empty());
      for (std::size_t k = 0; k < s.episodes.size(); ++k)
        REQUIRE(s.episodes[k].active == all[k]);
    }
    const int cur = store.current();
    CHECK(cur >= 1);
    CHECK(store.load(cur).episodes.size() >= 1);
    // The next save clears the dead writer's temporary file.
    store.save(first(all, 3), "after the crash");
    for (const auto& e : fs::directory_iterator(d.path))
      CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  }
}

TEST_CASE("the original's ASCII files round-trip", "[io][memory]") {
  temp_dir d;
  auto all = sheets(5);
  auto s = first(all, 5);
  io::export_original(s, d.path.string());
  CHECK(fs::file_size(d.path / "WMems77N.txt") == 2u * 1000 * 1000);
  auto back = io::import_original((d.path / "WMems77N.txt").string(),
                                  (d.path / "episodes.txt").string(), "");
  REQUIRE(back.episodes.size() == 5);
  for (std::size_t k = 0; k < 5; ++k)
    CHECK(back.episodes[k].active == all[k]);
  CHECK(back.unexplained.empty());
  // ThePresent.txt holds the last episode as 20 rows of 50.
  auto present =
    io::import_original("", "", (d.path / "ThePresent.txt").string());
  REQUIRE(present.episodes.size() == 1);
  CHECK(present.episodes[0].active == all[4]);
  // A connectivity with a connection no episode explains keeps it.
  auto text = io::read_file((d.path / "WMems77N.txt").string());
  text[2 * 7] = '1'; // row 0, column 7
  std::ofstream((d.path / "extra.txt").string()) << text;
  auto extra = io::import_original((d.path / "extra.txt").string(),
                                   (d.path / "episodes.txt").string(), "");
  CHECK(extra.unexplained == std::vector<std::pair<int, int>>{{0, 7}});
  CHECK(io::memory_of(extra).connectivity()(7, 0) == 1.0f);
  // Bad files are named with their line.
  std::ofstream((d.path / "bad.txt").string()) << "0 1 2\n";
  CHECK_THROWS_WITH(io::import_original("", (d.path / "bad.txt").string(), ""),
                    Catch::Contains("bad.txt' line 1")
                      && Catch::Contains("neither 0 nor 1"));
}
