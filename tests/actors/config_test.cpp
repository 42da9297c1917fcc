#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/memory.hpp"
#include "actors/node.hpp"
#include "actors/observer.hpp"
#include "actors/option_table.hpp"
#include "actors/pmp.hpp"
#include "actors/robot_io.hpp"
#include "actors/services.hpp"
#include "actors/world.hpp"
#include "neural/memory/episodic_memory.hpp"

using namespace darwin;

namespace {

std::string write_ini(const std::string& body) {
  static int n = 0;
  auto path = "/tmp/darwin_cfg_" + std::to_string(::getpid()) + "_"
              + std::to_string(n++) + ".ini";
  std::ofstream{path} << body;
  return path;
}

std::string load(const std::string& body) {
  node_config cfg;
  auto path = write_ini(body);
  auto msg = load_config(cfg, {}, path);
  std::remove(path.c_str());
  return msg;
}

} // namespace

TEST_CASE("the shipped single-node deployment loads", "[actors][config]") {
  node_config cfg;
  auto msg = load_config(
    cfg, {}, DARWIN_SOURCE_DIR "/config/deployments/single_node.ini");
  CHECK(msg.empty());
  CHECK(cfg.values.node == "cell");
  CHECK(cfg.values.max_restarts == 5);
  CHECK(cfg.values.request_timeout == std::chrono::seconds(5));
  CHECK(cfg.values.actors
        == std::vector<std::string>{"hubs", "memory", "pmp", "world", "vision",
                                    "opc", "robot_io", "grasp", "align",
                                    "observer"});
  CHECK(cfg.values.options<pmp_options>().robot == "tx90l");
  CHECK(cfg.values.options<robot_options>().controller == "world");
  CHECK(cfg.values.options<memory_options>().initial == "fuse_box");
}

TEST_CASE("nested sections of the deployment file arrive, and the command "
          "line still wins",
          "[actors][config]") {
  // CAF 0.17.6 alone skips [darwin.X] sections: load_config carries them.
  auto path = write_ini(
    "[darwin]\nnode=\"n\"\nactors=[\"hubs\"]\n[darwin.pmp]\nrobot=\"tx90l\"\n"
    "rpc-port=10600\n[darwin.memory]\ndir=\"/tmp/m\"\n"
    "recall-steps=800\ncontext-units=0\n"
    "context-per-episode=0\n");
  node_config cfg;
  CHECK(load_config(cfg, {}, path).empty());
  CHECK(cfg.values.options<pmp_options>().robot == "tx90l");
  CHECK(cfg.values.options<pmp_options>().rpc_port == 10600);
  CHECK(cfg.values.options<memory_options>().dir == "/tmp/m");
  CHECK(cfg.values.options<memory_options>().recall_steps == 800);
  CHECK(cfg.values.options<memory_options>().context_units == 0);
  node_config bad;
  CHECK(load_config(bad, {"--darwin.memory.context-per-episode=3000"}, path)
        == "darwin.memory.context-per-episode must be 1 to "
           "darwin.memory.context-units (0 when there are none)");
  node_config over;
  CHECK(load_config(over, {"--darwin.pmp.robot=rx130b"}, path).empty());
  CHECK(over.values.options<pmp_options>().robot == "rx130b");
  CHECK(over.values.options<memory_options>().dir == "/tmp/m");
  std::remove(path.c_str());
}

TEST_CASE("the command line wins over the deployment file",
          "[actors][config]") {
  node_config cfg;
  auto msg =
    load_config(cfg, {"--darwin.max-restarts=9"},
                DARWIN_SOURCE_DIR "/config/deployments/single_node.ini");
  CHECK(msg.empty());
  CHECK(cfg.values.max_restarts == 9);
}

TEST_CASE("a node starts with the scheduler set for latency, and its command "
          "line or file can set CAF's defaults back",
          "[actors][config]") {
  const char* key = "work-stealing.moderate-poll-attempts";
  const std::string single =
    DARWIN_SOURCE_DIR "/config/deployments/single_node.ini";
  node_config plain;
  CHECK(load_config(plain, {}, single) == "");
  CHECK(caf::get_or(plain, key, std::size_t{500}) == 0);
  CHECK(caf::get_or(plain, "middleman.workers", std::size_t{3}) == 0);
  node_config back;
  CHECK(
    load_config(back, {"--work-stealing.moderate-poll-attempts=500"}, single)
    == "");
  CHECK(caf::get_or(back, key, std::size_t{0}) == 500);
  node_config file;
  auto path = write_ini("[darwin]\nactors=[\"hubs\"]\n"
                        "[work-stealing]\nmoderate-poll-attempts=7\n");
  CHECK(load_config(file, {}, path) == "");
  std::remove(path.c_str());
  CHECK(caf::get_or(file, key, std::size_t{0}) == 7);
}

TEST_CASE("a deployment file with Windows line ends, a byte-order mark, a NUL "
          "or a section twice is refused, naming the file, the line and what "
          "to do",
          "[actors][config]") {
  auto refused = [](const std::string& body) {
    node_config cfg;
    auto path = write_ini(body);
    auto msg = load_config(cfg, {}, path);
    std::remove(path.c_str());
    return msg;
  };
  using Catch::Contains;
  CHECK_THAT(refused("[darwin]\r\nactors=[\"hubs\"]\r\n"),
             Contains("Windows line ends (CR LF) at line 1")
               && Contains("sed -i"));
  CHECK_THAT(refused("\xEF\xBB\xBF[darwin]\nactors=[\"hubs\"]\n"),
             Contains("byte-order mark"));
  CHECK_THAT(refused(std::string{"[darwin]\nactors=[\"hubs\"]\nnode=\"a"} + '\0'
                     + "b\"\n"),
             Contains("NUL byte at line 3"));
  CHECK_THAT(refused("[darwin]\nactors=[\"hubs\"]\n[darwin.memory]\n"
                     "recall-steps=10\n [darwin.memory] \nrecall-steps=20\n"),
             Contains("section [darwin.memory] appears twice (lines 3 and 5)"));
  CHECK(refused("[darwin]\nactors=[\"hubs\"]\n") == "");
}

TEST_CASE("a value of the wrong type is an error, not silently dropped",
          "[actors][config]") {
  CHECK_THAT(load("[darwin]\nmax-restarts=\"five\"\n"),
             Catch::Contains("darwin.max-restarts")
               && Catch::Contains("is not a whole number >= 1"));
  CHECK_THAT(load("[darwin]\nrequest-timeout=5\n"),
             Catch::Contains("is not a duration"));
  CHECK_THAT(load("[darwin]\nactors=\"hubs\"\n"),
             Catch::Contains("is not a list"));
}

TEST_CASE("bad deployment values get errors that name them",
          "[actors][config]") {
  CHECK_THAT(load("[darwin]\nmax-restarts=0\n"),
             Catch::Contains("max-restarts = 0 is not a whole number >= 1"));
  CHECK_THAT(load("[darwin]\nactors=[\"pmpx\"]\n"),
             Catch::Contains("unknown service 'pmpx'"));
  CHECK_THAT(load("[darwin]\nrestrat-window=1s\n"),
             Catch::Contains("unknown option darwin.restrat-window"));
  CHECK_THAT(load("[darwin]\non-escalation=\"panic\"\n"),
             Catch::Contains("on-escalation"));
  CHECK_THAT(
    load("[darwin.memory]\nrecall-kernels=\"avx3\"\n"),
    Catch::Contains("darwin.memory.recall-kernels")
      && Catch::Contains("is not one of auto, avx512, avx2, portable"));
  // An AVX2 build has no portable kernels, a portable build no AVX2 ones.
  const bool portable = neural::memory::best_recall_kernels()
                        == neural::memory::recall_kernels::portable;
  const std::string lacking = portable ? "avx2" : "portable",
                    having = portable ? "portable" : "avx2";
  CHECK_THAT(load("[darwin.memory]\nrecall-kernels=\"" + lacking + "\"\n"),
             Catch::Contains("recall-kernels " + lacking
                             + " are not available in this build"));
  CHECK(load("[darwin]\nactors=[\"hubs\"]\n[darwin.memory]\nrecall-kernels=\""
             + having + "\"\n")
          .empty());
  // #38 S9: before, 0 crashed the node with SIGFPE, 100000 with SIGABRT.
  CHECK_THAT(
    load("[darwin]\nactors=[\"hubs\"]\n[scheduler]\nmax-threads=0\n"),
    Catch::Contains("scheduler.max-threads = 0 is not a thread count"));
  CHECK_THAT(
    load("[darwin]\nactors=[\"hubs\"]\n[scheduler]\nmax-threads=100000\n"),
    Catch::Contains("scheduler.max-threads = 100000 is not a thread count"));
  CHECK(
    load("[darwin]\nactors=[\"hubs\"]\n[scheduler]\nmax-threads=2\n").empty());
  node_config cfg;
  CHECK_THAT(load_config(cfg, {}, "/nonexistent/deployment.ini"),
             Catch::Contains("cannot open deployment file"));
}

TEST_CASE("a service listed twice, or none, is refused at start-up",
          "[actors][config]") {
  auto twice = load("[darwin]\nactors=[\"hubs\", \"memory\", \"hubs\"]\n");
  CHECK(twice.find("'hubs' twice") != std::string::npos);
  auto none = load("[darwin]\nactors=[]\n");
  CHECK(none.find("names no service") != std::string::npos);
  auto missing = load("[darwin]\nnode=\"n\"\n");
  CHECK(missing.find("names no service") != std::string::npos);
  auto only_nested = load("[darwin.pmp]\nrobot=\"tx90l\"\n");
  CHECK(!only_nested.empty());
}

TEST_CASE("negative counts and ports are refused by name, in the file and on "
          "the command line",
          "[actors][config]") {
  auto m = load("[darwin]\nactors=[\"hubs\"]\nmax-restarts=-3\n");
  CHECK(m.find("darwin.max-restarts = -3 is not a whole number >= 1")
        != std::string::npos);
  auto p = load("[darwin]\nactors=[\"hubs\"]\n[darwin.pmp]\nrpc-port=-1\n");
  CHECK(p.find("darwin.pmp.rpc-port = -1") != std::string::npos);
  node_config cfg;
  auto c = load_config(
    cfg, {"--darwin.actors=[\"hubs\"]", "--darwin.pmp.rpc-port=-1"}, "");
  CHECK(c.find("node option --darwin.pmp.rpc-port: '-1' is not a whole "
               "number from 0 to 65535")
        != std::string::npos);
  CHECK(c.find("parser_error") == std::string::npos);
  node_config cfg2;
  auto u = load_config(cfg2, {"--darwin.bogus=3"}, "");
  CHECK(u
        == "unknown node option '--darwin.bogus' ('darwin run --long-help' "
           "lists them)");
}

TEST_CASE("every option's range comes from the one option table",
          "[actors][config]") {
  CHECK_THAT(
    load("[darwin]\nactors=[\"hubs\"]\n[darwin.pmp]\nrpc-port=70000\n"),
    Catch::Contains("darwin.pmp.rpc-port = 70000 is not a whole "
                    "number from 0 to 65535"));
  CHECK_THAT(
    load("[darwin]\nactors=[\"hubs\"]\n[darwin.memory]\nrecall-steps=0\n"),
    Catch::Contains("darwin.memory.recall-steps = 0 is not a whole number "
                    "from 1 to 100000"));
  node_config cfg;
  auto c = load_config(
    cfg, {"--darwin.actors=[\"hubs\"]", "--darwin.memory.context-units=30000"},
    "");
  CHECK(c == "darwin.memory.context-units must be 0-20000, not 30000");
  node_config big;
  auto p = load_config(
    big, {"--darwin.actors=[\"hubs\"]", "--darwin.pmp.rpc-port=70000"}, "");
  CHECK_THAT(p, Catch::Contains("--darwin.pmp.rpc-port")
                  && Catch::Contains("70000"));
}

TEST_CASE("docs/running.md shows the services and options the descriptors "
          "declare",
          "[actors][config]") {
  std::ifstream in{DARWIN_SOURCE_DIR "/docs/running.md"};
  std::string doc{std::istreambuf_iterator<char>(in), {}};
  REQUIRE(!doc.empty());
  const auto keys = node_option_keys();
  CHECK(keys.size() >= 25);
  // Written by 'darwin options --write docs/running.md': run it after
  // adding or changing an option.
  CHECK(generated_part(doc) == node_options_markdown());
  for (const auto& key : keys) {
    INFO(key);
    CHECK(doc.find("`darwin." + key + "`") != std::string::npos);
  }
  for (const auto& d : service_descriptors()) {
    INFO(d.name);
    CHECK(doc.find("| `" + d.name + "` |") != std::string::npos);
  }
}

TEST_CASE("each service of the one list has the descriptor of its own name",
          "[actors][config]") {
  // A descriptor made for another tag (describe_service<svc::hubs> in
  // pmp_descriptor) would offer a service twice and another none.
  std::vector<std::string> listed;
#define DARWIN_LIST_NAME(tag, handle_type) listed.push_back(svc::tag::name);
  DARWIN_SERVICES(DARWIN_LIST_NAME)
#undef DARWIN_LIST_NAME
  REQUIRE(listed.size() == service_descriptors().size());
  for (std::size_t i = 0; i < listed.size(); ++i) {
    CHECK(service_descriptors()[i].name == listed[i]);
    CHECK(find_service(listed[i]) == &service_descriptors()[i]);
    CHECK(builtin_services().count(listed[i]) == 1);
  }
}

TEST_CASE("a choice option is one of its names, in a file and on the "
          "command line",
          "[actors][config]") {
  node_config bad;
  CHECK(
    load_config(
      bad, {"--darwin.actors=[\"hubs\"]", "--darwin.observer.explore=ask"}, "")
    == "darwin.observer.explore must be one of help, quit, propose, "
       "random, not \"ask\"");
  node_config good;
  CHECK(load_config(good,
                    {"--darwin.actors=[\"hubs\"]",
                     "--darwin.observer.explore=random",
                     "--darwin.on-escalation=shutdown"},
                    "")
          .empty());
  CHECK(good.values.options<observer_options>().explore
        == io::observer::explore_policy::random);
  CHECK(good.values.on_escalation == escalation_policy::shutdown);
  node_config esc;
  CHECK(
    load_config(
      esc, {"--darwin.actors=[\"hubs\"]", "--darwin.on-escalation=panic"}, "")
    == "darwin.on-escalation must be one of report, shutdown, not "
       "\"panic\"");
}

TEST_CASE("a PMP robot other than the scene's brings its own cell, or the "
          "node refuses to boot",
          "[actors][config]") {
  const std::string single =
    std::string{DARWIN_SOURCE_DIR} + "/config/deployments/single_node.ini";
  node_config icub;
  CHECK(load_config(icub, {"--darwin.pmp.robot=icub"}, single).empty());
  CHECK(icub.values.options<world_options>().scene == "icub_table");
  CHECK(icub.values.options<vision_options>().camera == "icub_table");
  node_config tx;
  CHECK(load_config(tx, {}, single).empty());
  CHECK(tx.values.options<world_options>().scene == "fuse_box");
  CHECK(tx.values.options<vision_options>().camera == "carmine");
  node_config rx;
  CHECK(load_config(rx, {"--darwin.pmp.robot=rx130b"}, single).empty());
  CHECK(rx.values.options<world_options>().scene == "rx130b_cell");
  CHECK(rx.values.options<vision_options>().camera == "carmine_rx130b");
  // A camera the node chose stays.
  node_config front;
  CHECK(load_config(front,
                    {"--darwin.pmp.robot=rx130b",
                     "--darwin.vision.camera=carmine_front_rx130b"},
                    single)
          .empty());
  CHECK(front.values.options<vision_options>().camera
        == "carmine_front_rx130b");
  const auto dir = std::filesystem::path{"/tmp"}
                   / ("darwin_cfg_" + std::to_string(::getpid()));
  {
    // A robot whose robot.json names no cell.
    const auto from =
      std::filesystem::path{DARWIN_SOURCE_DIR} / "config" / "robots" / "rx130b";
    std::filesystem::remove_all(dir);
    std::filesystem::copy(from, dir);
    std::ifstream in{from / "robot.json"};
    std::string text{std::istreambuf_iterator<char>(in), {}};
    const std::string cell_line =
      "  \"cell\": {\"scene\": \"rx130b_cell\", \"camera\": "
      "\"carmine_rx130b\"},\n";
    REQUIRE(text.find(cell_line) != std::string::npos);
    text.erase(text.find(cell_line), cell_line.size());
    std::ofstream{dir / "robot.json", std::ios::trunc} << text;
    node_config none;
    CHECK(load_config(none,
                      {"--darwin.pmp.robot=" + (dir / "robot.json").string()},
                      single)
          == "the scene fuse_box has the tx90l but the PMP drives the "
             "rx130b, whose robot.json names no cell: choose a scene for it "
             "(--darwin.world.scene)");
  }
  // Another arm under the cell robot's name: refused, saying which.
  for (const char* other : {"icub", "rx130b"}) {
    const auto from =
      std::filesystem::path{DARWIN_SOURCE_DIR} / "config" / "robots" / other;
    std::filesystem::remove_all(dir);
    std::filesystem::copy(from, dir);
    std::ifstream in{from / "robot.json"};
    std::string text{std::istreambuf_iterator<char>(in), {}};
    const std::string name = std::string("\"name\": \"") + other + "\"";
    text.replace(text.find(name), name.size(), "\"name\": \"tx90l\"");
    std::ofstream{dir / "robot.json", std::ios::trunc} << text;
    node_config c;
    INFO(other);
    const auto why = load_config(
      c, {"--darwin.pmp.robot=" + (dir / "robot.json").string()}, single);
    if (std::string(other) == "icub")
      CHECK_THAT(why, Catch::Contains("has 10 joints (torso_pitch")
                        && Catch::Contains("has 6 (joint_1")
                        && Catch::Contains("plan for the arm it drives"));
    else
      CHECK_THAT(why, Catch::Contains("another kinematics"));
  }
  std::filesystem::remove_all(dir);
}
