#include "io/robot/robot_config.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "io/units.hpp"

namespace darwin::io {

namespace fs = std::filesystem;
using nlohmann::json;

bool robot_config::in_task_workspace(const Eigen::Vector3d& p) const {
  return (p.array() >= workspace_min.array()).all()
         && (p.array() <= workspace_max.array()).all();
}

bool robot_config::in_trusted_workspace(const Eigen::Vector3d& p) const {
  return (p.array() >= trusted_min().array()).all()
         && (p.array() <= trusted_max().array()).all();
}

namespace {

/// <prefix>/share/darwin/config for the running program when it sits in
/// <prefix>/bin (an installed darwin, or a consumer installed beside it).
std::string beside_executable() {
  std::error_code ec;
  auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec)
    return {};
  auto dir = exe.parent_path().parent_path() / "share" / "darwin" / "config";
  return fs::is_directory(dir / "robots", ec) ? dir.string() : std::string{};
}

} // namespace

std::string config_directory() {
  if (const char* env = std::getenv("DARWIN_CONFIG_DIR"); env && *env)
    return env;
  if (auto dir = beside_executable(); !dir.empty())
    return dir;
  std::error_code ec;
  if (fs::is_directory(fs::path{DARWIN_INSTALL_CONFIG_DIR} / "robots", ec))
    return DARWIN_INSTALL_CONFIG_DIR;
  return DARWIN_SOURCE_CONFIG_DIR;
}

bool is_source_config(const std::string& dir) {
  std::error_code ec;
  return fs::equivalent(dir, DARWIN_SOURCE_CONFIG_DIR, ec);
}

std::vector<std::string> shipped_robots() {
  std::vector<std::string> out;
  fs::path dir = fs::path{config_directory()} / "robots";
  std::error_code ec;
  for (auto& entry : fs::directory_iterator{dir, ec})
    if (fs::exists(entry.path() / "robot.json"))
      out.push_back(entry.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

struct reader {
  const std::string& file;
  const json& j;

  [[noreturn]] void fail(const std::string& field,
                         const std::string& what) const {
    throw std::runtime_error("robot file '" + file + "': " + field + " "
                             + what);
  }
  const json& at(const std::string& field) const {
    if (!j.contains(field))
      fail(field, "is missing");
    return j.at(field);
  }
  std::string str(const std::string& field) const {
    auto& v = at(field);
    if (!v.is_string())
      fail(field, "must be a string");
    return v.get<std::string>();
  }
  Eigen::VectorXd vec(const json& v, const std::string& field,
                      std::size_t n) const {
    if (!v.is_array() || (n != 0 && v.size() != n))
      fail(field, "must be an array of " + std::to_string(n) + " numbers");
    Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number())
        fail(field, "must hold numbers only");
      out[static_cast<Eigen::Index>(i)] = v[i].get<double>();
    }
    return out;
  }
};

int joint_index(const reader& rd, const serial_chain& chain, const json& name,
                const std::string& field) {
  if (!name.is_string())
    rd.fail(field, "must name a joint");
  const auto& js = chain.joints();
  for (std::size_t i = 0; i < js.size(); ++i)
    if (js[i].name == name.get<std::string>())
      return static_cast<int>(i);
  rd.fail(field, "names '" + name.get<std::string>()
                   + "', which is not a joint of the chain");
  return -1;
}

// "tool_down": [{"joint": "joint_5", "offset_deg": 180,
//                "terms": {"joint_2": -1, "joint_3": -1}}, ...]
std::vector<neural::joint_coupling>
read_couplings(const reader& rd, const json& v, const serial_chain& chain) {
  if (!v.is_array())
    rd.fail("tool_down", "must be an array of couplings");
  std::vector<neural::joint_coupling> out;
  for (const auto& c : v) {
    if (!c.is_object() || !c.contains("joint"))
      rd.fail("tool_down", "each coupling needs a \"joint\"");
    neural::joint_coupling x;
    x.joint = joint_index(rd, chain, c["joint"], "tool_down.joint");
    const auto off = c.value("offset_deg", json(0.0));
    if (!off.is_number())
      rd.fail("tool_down.offset_deg", "must be a number");
    x.offset = off.get<double>() * deg;
    const json terms = c.value("terms", json::object());
    if (!terms.is_object())
      rd.fail("tool_down.terms", "must map joint names to gains");
    for (const auto& [name, gain] : terms.items()) {
      if (!gain.is_number())
        rd.fail("tool_down.terms", "gains must be numbers");
      x.terms.emplace_back(
        joint_index(rd, chain, json(name), "tool_down.terms"),
        gain.get<double>());
    }
    out.push_back(x);
  }
  auto why = neural::check_couplings(out, static_cast<int>(chain.dof()));
  if (!why.empty())
    rd.fail("tool_down", why);
  return out;
}

} // namespace

robot_config load_robot(const std::string& name_or_path) {
  fs::path path{name_or_path};
  if (!fs::exists(path) || fs::is_directory(path)) {
    fs::path by_name =
      fs::path{config_directory()} / "robots" / name_or_path / "robot.json";
    if (fs::is_directory(path))
      by_name = path / "robot.json";
    if (!fs::exists(by_name)) {
      std::string known;
      for (auto& r : shipped_robots())
        known += (known.empty() ? "" : ", ") + r;
      throw std::runtime_error("unknown robot '" + name_or_path + "': no file "
                               + by_name.string() + " (shipped robots: " + known
                               + ")");
    }
    path = by_name;
  }
  const std::string file = path.string();
  json j;
  {
    std::ifstream in{file};
    if (!in)
      throw std::runtime_error("cannot read robot file '" + file + "'");
    try {
      j = json::parse(in);
    } catch (const json::exception& e) {
      throw std::runtime_error("robot file '" + file
                               + "' is not valid JSON: " + e.what());
    }
  }
  reader rd{file, j};
  robot_config rc;
  rc.directory = path.parent_path().string();
  rc.name = rd.str("name");
  rc.urdf_path = (path.parent_path() / rd.str("urdf")).string();
  rc.chain = serial_chain::from_urdf_file(rc.urdf_path, rd.str("base_link"),
                                          rd.str("tip_link"));
  const auto n = rc.chain.dof();
  auto& ws = rd.at("task_workspace_m");
  if (!ws.is_object() || !ws.contains("min") || !ws.contains("max"))
    rd.fail("task_workspace_m", "must be {\"min\": [x,y,z], \"max\": [x,y,z]}");
  rc.workspace_min = rd.vec(ws["min"], "task_workspace_m.min", 3);
  rc.workspace_max = rd.vec(ws["max"], "task_workspace_m.max", 3);
  if ((rc.workspace_min.array() >= rc.workspace_max.array()).any())
    rd.fail("task_workspace_m", "must have min < max on every axis");
  rc.sample_margin_m = j.value("sample_margin_m", 0.05);
  rc.sample_lower = rc.chain.lower_limits();
  rc.sample_upper = rc.chain.upper_limits();
  if (j.contains("sample_ranges_deg")) {
    auto& r = j["sample_ranges_deg"];
    if (!r.is_array() || r.size() != n)
      rd.fail("sample_ranges_deg", "must hold one [low, high] pair per joint ("
                                     + std::to_string(n) + ")");
    for (std::size_t i = 0; i < n; ++i) {
      auto pair = rd.vec(r[i], "sample_ranges_deg", 2);
      auto k = static_cast<Eigen::Index>(i);
      rc.sample_lower[k] = std::max(rc.sample_lower[k], pair[0] * deg);
      rc.sample_upper[k] = std::min(rc.sample_upper[k], pair[1] * deg);
      if (!(rc.sample_lower[k] < rc.sample_upper[k]))
        rd.fail("sample_ranges_deg", "leaves joint " + rc.chain.joints()[i].name
                                       + " no range inside its URDF limits");
    }
  }
  rc.rest = rd.vec(rd.at("rest_posture_deg"), "rest_posture_deg", n) * deg;
  if ((rc.rest.array() < rc.sample_lower.array()).any()
      || (rc.rest.array() > rc.sample_upper.array()).any())
    rd.fail("rest_posture_deg", "must lie inside sample_ranges_deg");
  auto& net = rd.at("network");
  for (auto& h : net.value("hidden", json::array({32, 41}))) {
    if (!h.is_number_integer() || h.get<int>() <= 0)
      rd.fail("network.hidden", "must hold positive integers");
    rc.hidden.push_back(h.get<int>());
  }
  rc.weights_path =
    (path.parent_path() / net.value("weights", std::string{"body_schema.json"}))
      .string();
  if (j.contains("cell")) {
    auto& c = j["cell"];
    if (!c.is_object() || !c.contains("scene") || !c["scene"].is_string()
        || (c.contains("camera") && !c["camera"].is_string()))
      rd.fail("cell", "must be {\"scene\": NAME, \"camera\": NAME}");
    rc.cell_scene = c["scene"].get<std::string>();
    rc.cell_camera = c.value("camera", std::string{});
  }
  if (j.contains("pmp")) {
    auto& p = j["pmp"];
    auto& pp = rc.pmp;
    pp.steps = p.value("steps", pp.steps);
    pp.duration_s = p.value("duration_s", pp.duration_s);
    pp.k_force = p.value("k_force", pp.k_force);
    pp.damping = p.value("damping_m2", pp.damping);
    pp.k_comfort = p.value("k_comfort", pp.k_comfort);
    pp.hold_steps = p.value("hold_steps", pp.hold_steps);
    pp.hold_tolerance_m = p.value("hold_tolerance_m", pp.hold_tolerance_m);
    pp.success_m = p.value("success_mm", pp.success_m * 1e3) * 1e-3;
    pp.via_overlap = p.value("via_overlap", pp.via_overlap);
    pp.wrist_joint = p.value("wrist_joint", pp.wrist_joint);
    pp.jacobian_every = p.value("jacobian_every", pp.jacobian_every);
    if (p.contains("admittance"))
      pp.admittance = rd.vec(p["admittance"], "pmp.admittance", n);
    if (pp.steps < 1 || !(pp.duration_s > 0) || !(pp.k_force > 0)
        || pp.hold_steps < 0 || !(pp.success_m > 0))
      rd.fail("pmp", "needs steps, duration_s, k_force, success_mm > 0");
    if (pp.wrist_joint >= static_cast<int>(n))
      rd.fail("pmp.wrist_joint", "is not a joint index");
  }
  if (j.contains("tool_down"))
    rc.pmp.tool_down = read_couplings(rd, j["tool_down"], rc.chain);
  return rc;
}

} // namespace darwin::io
