/// @file
/// The live view's parts besides its actor (actors/view_internal.hpp).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include <caf/send.hpp>

#include "actors/cli/console.hpp"
#include "actors/view_internal.hpp"
#include "io/files/token.hpp"
#include "io/log/log.hpp"
#include "io/rpc/line_server.hpp"
#include "io/trace/trace_convert.hpp"
#include "io/trace/trace_sink.hpp"
#include "io/world/cell_model.hpp"
#include "messages/atoms.hpp"

namespace darwin::view_detail {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Where the page is: `assets`, else the sources', else the installed.
std::string page_directory(const std::string& assets) {
  if (!assets.empty()) {
    if (!fs::exists(fs::path(assets) / "index.html"))
      throw std::runtime_error("darwin.view.assets " + assets
                               + " holds no index.html (the view's page)");
    return assets;
  }
  for (const char* dir : {DARWIN_SOURCE_VIEW_DIR, DARWIN_INSTALL_VIEW_DIR})
    if (fs::exists(fs::path(dir) / "index.html"))
      return dir;
  throw std::runtime_error(
    std::string("the view's page is neither in ") + DARWIN_SOURCE_VIEW_DIR
    + " nor in " + DARWIN_INSTALL_VIEW_DIR + ": set darwin.view.assets");
}

} // namespace

std::vector<io::view_mount> page_mounts(const std::string& assets) {
  const std::string page = page_directory(assets);
  std::vector<io::view_mount> m;
  m.push_back({"/", page});
  // The libraries, from the npm packages .ci/setup installs next to it.
  const fs::path modules = fs::path(page) / "node_modules";
  if (!fs::exists(modules / "three/build/three.module.js"))
    log::warn("the view's page needs three.js, not in " + modules.string()
              + ": bash .ci/setup build installs it (npm ci in io/view/web)");
  m.push_back({"/lib/three/", (modules / "three/build").string()});
  m.push_back(
    {"/lib/three-addons/", (modules / "three/examples/jsm").string()});
  return m;
}

io::view_server_options server_options(const node_context& ctx) {
  const auto& o = ctx.options<view_options>();
  if (!io::is_loopback(o.host))
    throw std::runtime_error(
      "darwin.view.host " + o.host
      + " is not a loopback address: the view serves loopback only (its "
        "page has no TLS); from another machine, tunnel to it: ssh -L "
      + std::to_string(o.port) + ":127.0.0.1:" + std::to_string(o.port)
      + " HOST");
  io::view_server_options s;
  s.host = o.host;
  s.port = o.any_port ? 0 : o.port;
  s.name = "darwin node '" + ctx.node + "'";
  if (!o.token_file.empty())
    s.token = io::read_token(o.token_file);
  s.mounts = page_mounts(o.assets);
  // The node's trace so far, as Perfetto opens it and as written.
  if (!ctx.trace.empty()) {
    const std::string path = ctx.trace;
    const auto sink = ctx.sink;
    auto flushed = [path, sink] {
      if (sink)
        sink->flush();
      return path;
    };
    s.routes.push_back({"/trace/perfetto.json", [flushed] {
                          return io::to_perfetto(io::read_trace(flushed()));
                        }});
    s.routes.push_back({"/trace/trace.jsonl", [flushed] {
                          std::ifstream in(flushed());
                          std::ostringstream out;
                          out << in.rdbuf();
                          return out.str();
                        }});
  }
  s.queue_limit = std::max<std::size_t>(o.trace_lines, 64);
  s.record_path = o.record;
  return s;
}

view_channels advertise_channels(io::foxglove_server& s) {
  const auto& sc = schemas();
  auto ad = [&](const char* topic, const char* schema, io::delivery d) {
    return s.advertise({topic, schema, sc.at(schema), d});
  };
  view_channels c;
  c.scene = ad("/scene", "foxglove.SceneUpdate", io::delivery::newest);
  c.tf = ad("/tf", "foxglove.FrameTransforms", io::delivery::newest);
  c.goal = ad("/darwin/goal", "darwin.Goal", io::delivery::newest);
  c.log = ad("/log", "foxglove.Log", io::delivery::queue);
  c.services = ad("/darwin/services", "darwin.Services", io::delivery::newest);
  c.memory = ad("/darwin/memory", "darwin.Memory", io::delivery::newest);
  c.console = ad("/darwin/console", "darwin.Console", io::delivery::queue);
  c.trace = ad("/darwin/trace", "darwin.Trace", io::delivery::queue);
  return c;
}

json log_of(const goal_progress& p) {
  // foxglove.Log levels: 2 info, 3 warning, 4 error.
  const bool bad = !p.ok || p.kind == progress_kind::failed;
  return {{"timestamp", stamp_json(io::trace_sink::now_ns())},
          {"level", bad ? 3 : 2},
          {"message", "goal " + std::to_string(p.goal) + " " + to_string(p.kind)
                        + ": " + p.text},
          {"name", "observer"},
          {"file", ""},
          {"line", 0}};
}

void publish_trace_lines(io::foxglove_server& s, uint32_t channel,
                         std::string_view lines) {
  const int64_t now = io::trace_sink::now_ns();
  while (!lines.empty()) {
    const auto nl = lines.find('\n');
    const auto line = lines.substr(0, nl);
    // Not the view's own polling: the page lists what the others say.
    if (!line.empty() && line.find("view#") == std::string_view::npos)
      s.publish(channel, now, std::string(line));
    if (nl == std::string_view::npos)
      break;
    lines.remove_prefix(nl + 1);
  }
}

view_consoles::view_consoles(std::shared_ptr<io::foxglove_server> server,
                             uint32_t channel)
  : server_(server)
  , channel_(channel) {}

caf::actor view_consoles::spawn(caf::actor_system& sys,
                                const node_handles& node,
                                std::shared_ptr<link> l) {
  cli::console_output out;
  auto weak = server_;
  const uint32_t ch = channel_;
  out.write = [l, weak, ch](const std::string& text) {
    {
      std::lock_guard<std::mutex> g{l->m};
      l->text += text;
    }
    if (auto s = weak.lock())
      s->publish(ch, io::trace_sink::now_ns(), json{{"text", text}}.dump());
  };
  out.done = [l](cli::line_result r) {
    io::view_reply reply;
    std::string text;
    {
      std::lock_guard<std::mutex> g{l->m};
      text = std::move(l->text);
      l->text.clear();
      if (l->waiting.empty())
        return;
      reply = std::move(l->waiting.front());
      l->waiting.pop_front();
    }
    reply(true, json{{"ok", r.ok}, {"text", text}}.dump());
  };
  return cli::spawn_console(sys, node, node.context, std::move(out));
}

void view_consoles::start(caf::actor_system& sys, const node_handles& node) {
  std::lock_guard<std::mutex> g{m_};
  if (main_)
    return;
  main_link_ = std::make_shared<link>();
  side_link_ = std::make_shared<link>();
  main_ = spawn(sys, node, main_link_);
  side_ = spawn(sys, node, side_link_);
}

bool view_consoles::up() const {
  std::lock_guard<std::mutex> g{m_};
  return static_cast<bool>(main_);
}

void view_consoles::stop() {
  std::lock_guard<std::mutex> g{m_};
  if (main_)
    caf::anon_send(main_, stop_atom::value);
  if (side_)
    caf::anon_send(side_, stop_atom::value);
  main_ = side_ = nullptr;
}

void view_consoles::run(const std::string& line, io::view_reply reply) {
  caf::actor to;
  std::shared_ptr<link> l;
  {
    std::lock_guard<std::mutex> g{m_};
    // A stop must not wait behind the goal it stops.
    const bool urgent = line.rfind("stop", 0) == 0;
    to = urgent ? side_ : main_;
    l = urgent ? side_link_ : main_link_;
  }
  if (!to) {
    reply(false, "the view's console is not up yet (it waits for the node's "
                 "supervisor); try again in a moment");
    return;
  }
  {
    std::lock_guard<std::mutex> g{l->m};
    l->waiting.push_back(std::move(reply));
  }
  cli::send_line(to, line);
}

void add_console_service(io::foxglove_server& s,
                         std::shared_ptr<view_consoles> consoles) {
  io::view_service v;
  v.name = "/console";
  v.type = "darwin.ConsoleLine";
  v.request_schema = schemas().at("darwin.ConsoleLine");
  v.response_schema = schemas().at("darwin.ConsoleReply");
  v.handler = [consoles](const std::string& request, io::view_reply reply) {
    const json j = json::parse(request, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("line")
        || !j["line"].is_string()) {
      reply(false, "a console call is {\"line\": \"asm comf\"}, not "
                     + request.substr(0, 80));
      return;
    }
    consoles->run(j["line"].get<std::string>(), std::move(reply));
  };
  s.add_service(std::move(v));
}

std::vector<capsule> arm_geometry::capsules(const std::string& robot,
                                            const std::vector<double>& q) {
  if (robot != name_ || !robot_) {
    name_ = robot;
    robot_ = std::make_shared<io::robot_config>(io::load_robot(robot));
    radius_ = io::resolved_bodies(*robot_).radius_m;
  }
  const auto& c = robot_->chain;
  std::vector<capsule> out;
  if (q.size() != c.dof())
    return out;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < c.dof(); ++i) {
    const auto& j = c.joints()[i];
    T = T * j.X_prev_joint;
    if (j.kind == io::chain_joint::revolute)
      T.rotate(Eigen::AngleAxisd(q[i], j.axis));
    else
      T.translate(j.axis * q[i]);
    const Eigen::Vector3d end = i + 1 < c.dof()
                                  ? c.joints()[i + 1].X_prev_joint.translation()
                                  : c.tip_offset().translation();
    const Eigen::Vector3d a = T.translation(), b = T * end;
    out.push_back({{a.x(), a.y(), a.z()},
                   {b.x(), b.y(), b.z()},
                   i < radius_.size() ? radius_[i] : 0.02});
  }
  return out;
}

} // namespace darwin::view_detail
