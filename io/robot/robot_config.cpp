#include "io/robot/robot_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>

#include <nlohmann/json.hpp>

#include "io/text/words.hpp"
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

// Refuses a key of `obj` (at `where`: "" for the top level, "pmp", ...)
// that is not in `allowed`, naming the closest valid one.
void check_keys(const reader& rd, const json& obj, const std::string& where,
                std::initializer_list<const char*> allowed) {
  if (!obj.is_object())
    return;
  for (const auto& [key, value] : obj.items()) {
    (void)value;
    bool known = false;
    for (const char* a : allowed)
      known = known || key == a;
    if (known)
      continue;
    std::string best, all;
    std::size_t best_d = ~std::size_t{0};
    for (const char* a : allowed) {
      // A key that begins the other (a unit left out or added) is close.
      const std::string v = a;
      auto d = edit_distance(key, v);
      if (v.rfind(key, 0) == 0 || key.rfind(v, 0) == 0)
        d = std::min<std::size_t>(d, 1);
      if (d < best_d) {
        best_d = d;
        best = a;
      }
      all += (all.empty() ? "" : ", ") + std::string(a);
    }
    const std::string field = where.empty() ? key : where + "." + key;
    rd.fail(field, "is not a key of robot.json"
                     + std::string(where.empty() ? "" : "'s " + where)
                     + ": did you mean \"" + best + "\"? (valid: " + all
                     + "; docs/robot_json.md)");
  }
}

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
    check_keys(rd, c, "tool_down", {"joint", "offset_deg", "terms"});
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

std::vector<int> default_hidden(std::size_t joints, double box_diagonal_m) {
  const double base = joints <= 7 ? 64 : 96;
  const double grow = std::clamp(box_diagonal_m / 0.75, 1.0, 2.0);
  const int width = 8 * static_cast<int>(std::lround(base * grow / 8));
  return {width, width};
}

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
  if (!j.is_object())
    rd.fail("(the document)", "must be a JSON object");
  check_keys(rd, j, "",
             {"name", "description", "cell", "urdf", "base_link", "tip_link",
              "task_workspace_m", "sample_margin_m", "sample_ranges_deg",
              "rest_posture_deg", "network", "pmp", "tool_down", "bodies"});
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
  check_keys(rd, ws, "task_workspace_m", {"min", "max"});
  rc.workspace_min = rd.vec(ws["min"], "task_workspace_m.min", 3);
  rc.workspace_max = rd.vec(ws["max"], "task_workspace_m.max", 3);
  if ((rc.workspace_min.array() >= rc.workspace_max.array()).any())
    rd.fail("task_workspace_m", "must have min < max on every axis");
  if (j.contains("sample_margin_m")) {
    if (!j["sample_margin_m"].is_number() || j["sample_margin_m"] < 0)
      rd.fail("sample_margin_m", "must be a length >= 0 in m");
    rc.sample_margin_m = j["sample_margin_m"].get<double>();
  }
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
      const auto& jn = rc.chain.joints()[i];
      char what[256];
      // A part in a million of a degree: the URDF's radians printed in
      // degrees round-trip.
      const double tol = 1e-6;
      if (!(pair[0] < pair[1])) {
        std::snprintf(what, sizeof what,
                      "gives joint %s (entry %zu) [%g, %g] deg: low must be "
                      "below high",
                      jn.name.c_str(), i + 1, pair[0], pair[1]);
        rd.fail("sample_ranges_deg", what);
      }
      if (pair[0] < jn.lower / deg - tol || pair[1] > jn.upper / deg + tol) {
        std::snprintf(what, sizeof what,
                      "gives joint %s (entry %zu) [%g, %g] deg, beyond its "
                      "URDF limits [%.6g, %.6g] deg",
                      jn.name.c_str(), i + 1, pair[0], pair[1], jn.lower / deg,
                      jn.upper / deg);
        rd.fail("sample_ranges_deg", what);
      }
      rc.sample_lower[k] = std::max(jn.lower, pair[0] * deg);
      rc.sample_upper[k] = std::min(jn.upper, pair[1] * deg);
    }
  }
  rc.rest = rd.vec(rd.at("rest_posture_deg"), "rest_posture_deg", n) * deg;
  if ((rc.rest.array() < rc.sample_lower.array()).any()
      || (rc.rest.array() > rc.sample_upper.array()).any())
    rd.fail("rest_posture_deg", "must lie inside sample_ranges_deg");
  if (j.contains("bodies")) {
    const auto& b = j["bodies"];
    if (!b.is_object())
      rd.fail("bodies", "must be {\"masses_kg\": [one per joint], "
                        "\"radii_m\": [...], \"base_mass_kg\": m, "
                        "\"source\": TEXT}");
    check_keys(rd, b, "bodies",
               {"masses_kg", "radii_m", "base_mass_kg", "source"});
    for (const char* k : {"masses_kg", "radii_m"}) {
      if (!b.contains(k))
        continue;
      const auto v = rd.vec(b[k], std::string("bodies.") + k, n);
      if ((v.array() <= 0).any())
        rd.fail(std::string("bodies.") + k, "must hold positive numbers");
      auto& out =
        std::string(k) == "masses_kg" ? rc.bodies.mass_kg : rc.bodies.radius_m;
      out.assign(v.data(), v.data() + v.size());
    }
    if (b.contains("base_mass_kg")) {
      if (!b["base_mass_kg"].is_number() || b["base_mass_kg"] < 0)
        rd.fail("bodies.base_mass_kg", "must be a mass >= 0 in kg");
      rc.bodies.base_mass_kg = b["base_mass_kg"].get<double>();
    }
    if (b.contains("source")) {
      if (!b["source"].is_string())
        rd.fail("bodies.source", "must be a string");
      rc.bodies.source = b["source"].get<std::string>();
    }
  }
  auto& net = rd.at("network");
  if (!net.is_object())
    rd.fail("network", "must be {\"hidden\": [sizes], \"weights\": FILE}");
  check_keys(rd, net, "network", {"hidden", "weights"});
  const double diagonal = (rc.workspace_max - rc.workspace_min).norm();
  for (auto& h : net.value("hidden", json(default_hidden(n, diagonal)))) {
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
    check_keys(rd, c, "cell", {"scene", "camera"});
    rc.cell_scene = c["scene"].get<std::string>();
    rc.cell_camera = c.value("camera", std::string{});
  }
  if (j.contains("pmp")) {
    auto& p = j["pmp"];
    if (!p.is_object())
      rd.fail("pmp", "must be an object of the PMP's parameters");
    check_keys(rd, p, "pmp",
               {"steps", "duration_s", "k_force_per_step", "damping_m2",
                "k_comfort_per_step", "hold_steps", "hold_tolerance_m",
                "success_mm", "via_overlap_fraction", "wrist_joint",
                "jacobian_every_steps", "admittance_ratio"});
    auto& pp = rc.pmp;
    auto number = [&](const char* key, double def) {
      if (!p.contains(key))
        return def;
      if (!p[key].is_number())
        rd.fail(std::string("pmp.") + key, "must be a number");
      return p[key].get<double>();
    };
    // A PMP relaxation is a few thousand steps: a count past this makes a
    // reach run for hours (#38 S16: steps 1e9 hung `pmp evaluate`).
    constexpr long long most_steps = 100000;
    auto count = [&](const char* key, int def) {
      if (!p.contains(key))
        return def;
      if (!p[key].is_number_integer())
        rd.fail(std::string("pmp.") + key, "must be a whole number");
      const auto v = p[key].get<long long>();
      if (v > most_steps)
        rd.fail(std::string("pmp.") + key,
                "is " + std::to_string(v) + ": at most "
                  + std::to_string(most_steps)
                  + " (a reach would run for hours)");
      return static_cast<int>(v);
    };
    pp.steps = count("steps", pp.steps);
    pp.duration_s = number("duration_s", pp.duration_s);
    pp.k_force = number("k_force_per_step", pp.k_force);
    pp.damping = number("damping_m2", pp.damping);
    pp.k_comfort = number("k_comfort_per_step", pp.k_comfort);
    pp.hold_steps = count("hold_steps", pp.hold_steps);
    pp.hold_tolerance_m = number("hold_tolerance_m", pp.hold_tolerance_m);
    pp.success_m = number("success_mm", pp.success_m * 1e3) * 1e-3;
    pp.via_overlap = number("via_overlap_fraction", pp.via_overlap);
    pp.jacobian_every = count("jacobian_every_steps", pp.jacobian_every);
    if (p.contains("wrist_joint")) {
      if (p["wrist_joint"].is_number()) {
        std::string names;
        for (const auto& jn : rc.chain.joints())
          names += (names.empty() ? "" : ", ") + jn.name;
        rd.fail("pmp.wrist_joint", "must name a joint of the chain (one of "
                                     + names + "), not give an index");
      }
      pp.wrist_joint =
        joint_index(rd, rc.chain, p["wrist_joint"], "pmp.wrist_joint");
    }
    if (p.contains("admittance_ratio"))
      pp.admittance = rd.vec(p["admittance_ratio"], "pmp.admittance_ratio", n);
    if (pp.steps < 1 || !(pp.duration_s > 0) || !(pp.k_force > 0)
        || pp.hold_steps < 0 || !(pp.success_m > 0) || pp.jacobian_every < 1)
      rd.fail("pmp", "needs steps, duration_s, k_force_per_step, success_mm, "
                     "jacobian_every_steps > 0 and hold_steps >= 0");
    if (!(pp.k_force <= 1) || pp.k_comfort < 0 || pp.via_overlap < 0
        || pp.via_overlap >= 1)
      rd.fail("pmp", "needs k_force_per_step in (0, 1], k_comfort_per_step "
                     ">= 0 and via_overlap_fraction in [0, 1)");
  }
  if (j.contains("tool_down"))
    rc.pmp.tool_down = read_couplings(rd, j["tool_down"], rc.chain);
  return rc;
}

} // namespace darwin::io
