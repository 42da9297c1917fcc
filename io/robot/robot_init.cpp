#include "io/robot/robot_init.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/robot/kinematics.hpp"
#include "io/robot/robot_config.hpp"
#include "io/units.hpp"

namespace darwin::io {

using nlohmann::json;

namespace {

double round_to(double v, double step) {
  return std::round(v / step) * step;
}

// robot.json as the shipped ones are written: a key per line, nested
// objects a key per line, arrays on one line.
std::string robot_json_text(const nlohmann::ordered_json& j) {
  std::string out = "{\n";
  std::size_t i = 0;
  for (const auto& [key, value] : j.items()) {
    out += "  " + nlohmann::ordered_json(key).dump() + ": ";
    if (value.is_object()) {
      out += "{\n";
      std::size_t k = 0;
      for (const auto& [sub, v] : value.items())
        out += "    " + nlohmann::ordered_json(sub).dump() + ": " + v.dump()
               + (++k < value.size() ? ",\n" : "\n");
      out += "  }";
    } else {
      out += value.dump();
    }
    out += ++i < j.size() ? ",\n" : "\n";
  }
  return out + "}\n";
}

double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

} // namespace

robot_draft draft_robot(const robot_draft_options& o) {
  robot_draft d;
  auto guess = guess_chain(o.urdf);
  d.base = o.base.empty() ? guess.base : o.base;
  d.tip = o.tip.empty() ? guess.tip : o.tip;
  d.name = o.name.empty() ? guess.robot : o.name;
  const auto chain = serial_chain::from_urdf_file(o.urdf, d.base, d.tip);
  const auto n = static_cast<Eigen::Index>(chain.dof());
  for (const auto& j : chain.joints()) {
    if (j.kind != chain_joint::revolute)
      throw std::runtime_error("joint '" + j.name
                               + "' is prismatic: robot init drafts chains of "
                                 "revolute joints (write robot.json by hand; "
                                 "docs/robot_json.md)");
    d.joints.push_back(j.name);
  }
  const Eigen::VectorXd lo = chain.lower_limits(), hi = chain.upper_limits();
  // Tips of random configurations within the limits.
  std::mt19937_64 rng{o.seed};
  std::uniform_real_distribution<double> u{0, 1};
  std::vector<Eigen::Vector3d> tips;
  std::vector<Eigen::VectorXd> configs;
  Eigen::VectorXd q(n);
  for (std::size_t k = 0; k < o.samples; ++k) {
    for (Eigen::Index j = 0; j < n; ++j)
      q[j] = lo[j] + (hi[j] - lo[j]) * u(rng);
    tips.push_back(chain.position(q));
    configs.push_back(q);
    d.reach_m = std::max(d.reach_m, tips.back().norm());
  }
  // In front of the robot: +x of the base (REP 103), beyond a tenth of the
  // reach. The box: centred on the median of those tips, each side 40 % of
  // their 5-95 % span, in cm.
  std::vector<double> axis[3];
  for (const auto& p : tips)
    if (p.x() > 0.1 * d.reach_m)
      for (int a = 0; a < 3; ++a)
        axis[a].push_back(p[a]);
  if (axis[0].size() < 100)
    throw std::runtime_error(
      "robot '" + d.name + "': fewer than 100 of " + std::to_string(o.samples)
      + " sampled tips lie in front of " + d.base
      + " (+x): is the base link right? (--base, --tip)");
  for (int a = 0; a < 3; ++a) {
    const double mid = quantile(axis[a], 0.5);
    const double span = quantile(axis[a], 0.95) - quantile(axis[a], 0.05);
    const double half = std::max(0.01, round_to(0.2 * span, 0.01));
    d.box_min[a] = round_to(mid, 0.01) - half;
    d.box_max[a] = round_to(mid, 0.01) + half;
  }
  d.margin_m = std::max(0.01, round_to(0.05 * d.reach_m, 0.01));
  const Eigen::Vector3d tmin = d.box_min.array() - d.margin_m,
                        tmax = d.box_max.array() + d.margin_m;
  auto in = [](const Eigen::Vector3d& p, const Eigen::Vector3d& a,
               const Eigen::Vector3d& b) {
    return (p.array() >= a.array()).all() && (p.array() <= b.array()).all();
  };
  // The rest posture: of the configurations whose tip lies in the middle
  // of the box (its central half on each axis), the one farthest from its
  // joint limits (the smallest share of range to the nearest limit,
  // largest).
  const Eigen::Vector3d mid_lo = d.box_min + 0.25 * (d.box_max - d.box_min),
                        mid_hi = d.box_max - 0.25 * (d.box_max - d.box_min);
  double best = -1;
  Eigen::VectorXd rest = 0.5 * (lo + hi);
  for (std::size_t k = 0; k < tips.size(); ++k) {
    if (!in(tips[k], mid_lo, mid_hi))
      continue;
    const auto& c = configs[k];
    double worst = 1;
    for (Eigen::Index j = 0; j < n; ++j)
      worst =
        std::min(worst, std::min(c[j] - lo[j], hi[j] - c[j]) / (hi[j] - lo[j]));
    if (worst > best) {
      best = worst;
      rest = c;
    }
  }
  if (best < 0)
    throw std::runtime_error("robot '" + d.name
                             + "': no sampled configuration puts the tip in "
                               "the middle of the drafted task box; sample "
                               "more (--samples)");
  for (Eigen::Index j = 0; j < n; ++j)
    rest[j] = std::round(rest[j] / deg) * deg;
  // The sample ranges: the rest posture +- w (whole degrees, inside the
  // limits), w the smallest of 30, 45, ... 180 deg whose configurations'
  // tips reach 98 % of the box's 6 x 6 x 6 cells: the body schema learns
  // one family of postures around the rest (a narrower range trains a more
  // accurate schema and keeps reaches on one branch), wide enough for the
  // whole box.
  Eigen::VectorXd rlo = lo, rhi = hi;
  std::size_t in_ranges = 0, kept = 0;
  for (const double w_deg :
       {30.0, 45.0, 60.0, 75.0, 90.0, 120.0, 150.0, 180.0}) {
    for (Eigen::Index j = 0; j < n; ++j) {
      rlo[j] =
        std::max(std::ceil(lo[j] / deg - 1e-9) * deg, rest[j] - w_deg * deg);
      rhi[j] =
        std::min(std::floor(hi[j] / deg + 1e-9) * deg, rest[j] + w_deg * deg);
    }
    std::vector<char> hit(6 * 6 * 6, 0);
    kept = 0;
    in_ranges = o.samples / 2;
    for (std::size_t k = 0; k < in_ranges; ++k) {
      for (Eigen::Index j = 0; j < n; ++j)
        q[j] = rlo[j] + (rhi[j] - rlo[j]) * u(rng);
      const Eigen::Vector3d p = chain.position(q);
      kept += in(p, tmin, tmax);
      if (!in(p, d.box_min, d.box_max))
        continue;
      int cell = 0;
      for (int a = 0; a < 3; ++a)
        cell = 6 * cell
               + std::min(5, static_cast<int>(6 * (p[a] - d.box_min[a])
                                              / (d.box_max[a] - d.box_min[a])));
      hit[static_cast<std::size_t>(cell)] = 1;
    }
    const double covered =
      static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / hit.size();
    d.range_deg = w_deg;
    d.box_coverage = covered;
    if (covered >= 0.98)
      break;
  }
  // What generate keeps: of the configurations in the ranges.
  d.kept_fraction = static_cast<double>(kept)
                    / static_cast<double>(std::max<std::size_t>(1, in_ranges));
  d.hidden = default_hidden(chain.dof(), (d.box_max - d.box_min).norm());
  json ranges = json::array(), rest_deg = json::array();
  for (Eigen::Index j = 0; j < n; ++j) {
    ranges.push_back({std::round(rlo[j] / deg), std::round(rhi[j] / deg)});
    rest_deg.push_back(std::clamp(std::round(rest[j] / deg),
                                  std::round(rlo[j] / deg),
                                  std::round(rhi[j] / deg)));
  }
  auto v3 = [](const Eigen::Vector3d& v) {
    return json::array({std::round(v.x() * 100) / 100,
                        std::round(v.y() * 100) / 100,
                        std::round(v.z() * 100) / 100});
  };
  // The task-space damping scales with the arm: (1 % of its reach)^2.
  char damping[32];
  std::snprintf(damping, sizeof damping, "%.0e", std::pow(0.01 * d.reach_m, 2));
  nlohmann::ordered_json j = {
    {"name", d.name},
    {"description", "drafted by darwin robot init from " + o.urdf + " ("
                      + std::to_string(chain.dof()) + " joints, " + d.base
                      + " -> " + d.tip + "): check docs/robot_json.md"},
    {"urdf", o.urdf_entry},
    {"base_link", d.base},
    {"tip_link", d.tip},
    {"task_workspace_m", {{"min", v3(d.box_min)}, {"max", v3(d.box_max)}}},
    {"sample_margin_m", d.margin_m},
    {"sample_ranges_deg", ranges},
    {"rest_posture_deg", rest_deg},
    {"network", {{"hidden", d.hidden}, {"weights", "body_schema.json"}}},
    {"pmp",
     {{"steps", 1000},
      {"duration_s", 5},
      {"k_force_per_step", 0.6},
      {"damping_m2", std::stod(damping)},
      {"k_comfort_per_step", 0.02},
      {"hold_steps", 300},
      {"success_mm", 1.0}}}};
  d.text = robot_json_text(j);
  char line[320];
  std::snprintf(line, sizeof line,
                "task_workspace_m: a guess, a box in front of %s (+x, REP "
                "103) around the median of the reachable tips there; put it "
                "where %s will work (a reach of %.2f m was sampled)",
                d.base.c_str(), d.name.c_str(), d.reach_m);
  d.checks.push_back(line);
  d.checks.push_back(
    "sample_ranges_deg: the rest posture +- "
    + std::to_string(static_cast<int>(d.range_deg))
    + " deg (within the URDF's limits), the narrowest that reaches "
    + std::to_string(static_cast<int>(100 * d.box_coverage))
    + " % of the box; narrow them to the posture family you want (e.g. "
      "elbow up, wrist not flipped): a smaller range trains a more accurate "
      "body schema and keeps reaches on one branch");
  d.checks.push_back(
    "rest_posture_deg: the sampled posture reaching the box's middle "
    "with its joints farthest from their limits; use "
    "the robot's real home if it has one");
  std::snprintf(line, sizeof line,
                "network.hidden %s: the size darwin uses for %zu joints and "
                "a task workspace of %.2f m across (wider for a larger box)",
                json(d.hidden).dump().c_str(), chain.dof(),
                (d.box_max - d.box_min).norm());
  d.checks.push_back(line);
  d.checks.push_back("tool_down is not drafted: if the robot grasps from "
                     "above, fit it with `darwin body-schema synergy`");
  for (const auto& jn : chain.joints())
    if (jn.upper - jn.lower >= 2 * M_PI - 1e-9)
      d.checks.push_back("joint " + jn.name
                         + " turns a full circle: it is sampled over "
                           "[-180, 180] deg; narrow its range if it need not");
  if (d.kept_fraction < 0.002) {
    std::snprintf(line, sizeof line,
                  "only %.3f %% of the configurations reach the box and "
                  "margin: generate will be slow; narrow sample_ranges_deg",
                  100 * d.kept_fraction);
    d.checks.push_back(line);
  }
  return d;
}

} // namespace darwin::io
