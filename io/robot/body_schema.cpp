#include "io/robot/body_schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"
#include "io/units.hpp"

namespace darwin::io {

using nlohmann::json;

// -- sampling
// ------------------------------------------------------------------

body_samples generate_samples(const robot_config& robot, std::size_t n,
                              uint64_t seed, sample_space space) {
  const auto dof = static_cast<Eigen::Index>(robot.chain.dof());
  body_samples s;
  s.robot = robot.name;
  s.q.resize(dof, static_cast<Eigen::Index>(n));
  s.x.resize(3, static_cast<Eigen::Index>(n));
  const Eigen::VectorXd lo = space == sample_space::task
                               ? robot.sample_lower
                               : robot.chain.lower_limits();
  const Eigen::VectorXd hi = space == sample_space::task
                               ? robot.sample_upper
                               : robot.chain.upper_limits();
  std::mt19937_64 rng{seed};
  std::uniform_real_distribution<double> u{0.0, 1.0};
  Eigen::VectorXd q(dof);
  std::size_t kept = 0, tried = 0;
  const std::size_t max_tries = 2000 * std::max<std::size_t>(n, 1000);
  while (kept < n) {
    if (++tried > max_tries)
      throw std::runtime_error(
        "robot '" + robot.name
        + "': fewer than 1 in 2000 configurations of "
          "sample_ranges_deg reach the task workspace; check both");
    for (Eigen::Index j = 0; j < dof; ++j)
      q[j] = lo[j] + (hi[j] - lo[j]) * u(rng);
    Eigen::Vector3d p = robot.chain.position(q);
    if (space == sample_space::task && !robot.in_trusted_workspace(p))
      continue;
    auto k = static_cast<Eigen::Index>(kept++);
    s.q.col(k) = q;
    // Component-wise: GCC 12 falsely warns (-Warray-bounds) on the AVX copy
    // of a Vector3d into a column block.
    for (Eigen::Index r = 0; r < 3; ++r)
      s.x(r, k) = p[r];
  }
  return s;
}

// -- sample files
// --------------------------------------------------------------

namespace {

constexpr const char* samples_format = "darwin-body-schema-samples";

} // namespace

void save_samples(const body_samples& s, const std::string& path) {
  const auto n = s.q.cols();
  const auto rows = s.q.rows() + 3;
  std::string payload(static_cast<std::size_t>(n * rows) * sizeof(double),
                      '\0');
  auto* out = reinterpret_cast<char*>(payload.data());
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < s.q.rows(); ++j, out += sizeof(double))
      std::memcpy(out, &s.q(j, i), sizeof(double));
    for (Eigen::Index j = 0; j < 3; ++j, out += sizeof(double))
      std::memcpy(out, &s.x(j, i), sizeof(double));
  }
  json header = {{"format", samples_format},
                 {"version", 1},
                 {"robot", s.robot},
                 {"joints", s.q.rows()},
                 {"samples", n},
                 {"units", {{"q", "rad"}, {"x", "m"}}},
                 {"encoding", "float64-le rows: q..., x, y, z"},
                 {"checksum", "fnv1a64:" + fnv1a64_hex(payload)}};
  write_file_atomically(path, header.dump() + "\n" + payload);
}

body_samples load_samples(const std::string& path) {
  auto data = read_file(path);
  auto nl = data.find('\n');
  if (nl == std::string::npos)
    throw std::runtime_error("'" + path + "' is not a darwin sample file");
  json h;
  try {
    h = json::parse(data.substr(0, nl));
  } catch (const json::exception&) {
    throw std::runtime_error("'" + path
                             + "' is not a darwin sample file (bad header)");
  }
  if (h.value("format", "") != samples_format)
    throw std::runtime_error("'" + path + "' is not a darwin sample file");
  if (h.value("version", 0) != 1)
    throw std::runtime_error("'" + path + "': unsupported sample file version "
                             + std::to_string(h.value("version", 0)));
  body_samples s;
  s.robot = h.value("robot", "");
  auto joints = h.at("joints").get<Eigen::Index>();
  auto n = h.at("samples").get<Eigen::Index>();
  std::string_view payload{data.data() + nl + 1, data.size() - nl - 1};
  auto expect = static_cast<std::size_t>(n * (joints + 3)) * sizeof(double);
  if (payload.size() != expect)
    throw std::runtime_error("'" + path + "' is truncated: "
                             + std::to_string(payload.size()) + " bytes of "
                             + std::to_string(expect));
  if (h.value("checksum", "") != "fnv1a64:" + fnv1a64_hex(payload))
    throw std::runtime_error("'" + path + "' is corrupt: checksum mismatch");
  s.q.resize(joints, n);
  s.x.resize(3, n);
  const char* in = payload.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < joints; ++j, in += sizeof(double))
      std::memcpy(&s.q(j, i), in, sizeof(double));
    for (Eigen::Index j = 0; j < 3; ++j, in += sizeof(double))
      std::memcpy(&s.x(j, i), in, sizeof(double));
  }
  return s;
}

// -- Proximal.txt / Distal.txt
// -------------------------------------------------

namespace {

constexpr double rad_to_deg = 180.0 / M_PI;

std::vector<std::vector<double>> read_rows(const std::string& path,
                                           std::size_t width) {
  std::ifstream in{path};
  if (!in)
    throw std::runtime_error("cannot read '" + path + "'");
  std::vector<std::vector<double>> rows;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls{line};
    std::vector<double> row;
    for (double v; ls >> v;)
      row.push_back(v);
    if (row.empty() && ls.eof())
      continue; // blank line
    if (!ls.eof() || (width != 0 && row.size() != width))
      throw std::runtime_error(path + ":" + std::to_string(lineno)
                               + ": expected " + std::to_string(width)
                               + " numbers");
    if (width == 0)
      width = row.size();
    rows.push_back(std::move(row));
  }
  return rows;
}

} // namespace

void export_proximal_distal(const body_samples& s, const std::string& proximal,
                            const std::string& distal) {
  std::ostringstream p, d;
  p.precision(10);
  d.precision(10);
  for (Eigen::Index i = 0; i < s.q.cols(); ++i) {
    for (Eigen::Index j = 0; j < s.q.rows(); ++j)
      p << (j ? " " : "") << s.q(j, i) * rad_to_deg;
    p << "\n";
    d << s.x(0, i) * 1e3 << " " << s.x(1, i) * 1e3 << " " << s.x(2, i) * 1e3
      << "\n";
  }
  write_file_atomically(proximal, p.str());
  write_file_atomically(distal, d.str());
}

body_samples import_proximal_distal(const std::string& robot,
                                    const std::string& proximal,
                                    const std::string& distal) {
  auto qs = read_rows(proximal, 0);
  auto xs = read_rows(distal, 3);
  if (qs.size() != xs.size())
    throw std::runtime_error("'" + proximal + "' has "
                             + std::to_string(qs.size()) + " rows but '"
                             + distal + "' has " + std::to_string(xs.size()));
  if (qs.empty())
    throw std::runtime_error("'" + proximal + "' holds no samples");
  body_samples s;
  s.robot = robot;
  auto n = static_cast<Eigen::Index>(qs.size());
  auto dof = static_cast<Eigen::Index>(qs[0].size());
  s.q.resize(dof, n);
  s.x.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < dof; ++j)
      s.q(j, i) = qs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]
                  / rad_to_deg;
    for (Eigen::Index j = 0; j < 3; ++j)
      s.x(j, i) =
        xs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] * 1e-3;
  }
  return s;
}

// -- weights files
// -------------------------------------------------------------

namespace {

constexpr const char* model_format = "darwin-body-schema";

json to_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::VectorXd vector_field(const json& j, const char* field, Eigen::Index n,
                             const std::string& path) {
  if (!j.contains(field) || !j[field].is_array()
      || static_cast<Eigen::Index>(j[field].size()) != n)
    throw std::runtime_error("model '" + path + "': " + field + " must hold "
                             + std::to_string(n) + " numbers");
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i)
    v[i] = j[field][static_cast<std::size_t>(i)].get<double>();
  return v;
}

} // namespace

std::string chain_digest(const serial_chain& chain) {
  std::ostringstream t;
  t.precision(9);
  t << chain.base_link() << " " << chain.tip_link() << "\n";
  auto frame = [&](const Eigen::Isometry3d& X) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        t << " " << (std::abs(X(r, c)) < 1e-12 ? 0.0 : X(r, c));
  };
  for (const auto& j : chain.joints()) {
    t << j.name << " " << (j.kind == chain_joint::revolute ? "R" : "P");
    frame(j.X_prev_joint);
    t << " " << j.axis.x() << " " << j.axis.y() << " " << j.axis.z() << " "
      << j.lower << " " << j.upper << "\n";
  }
  frame(chain.tip_offset());
  return "fnv1a64:" + fnv1a64_hex(t.str());
}

namespace {

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

// What a model is trained for, as the model file records it.
json binding_of(const robot_config& r) {
  json joints = json::array();
  for (const auto& j : r.chain.joints())
    joints.push_back(j.name);
  json ranges = json::array();
  for (Eigen::Index i = 0; i < r.sample_lower.size(); ++i)
    ranges.push_back({r.sample_lower[i] / deg, r.sample_upper[i] / deg});
  return {{"chain",
           {{"digest", chain_digest(r.chain)},
            {"base_link", r.chain.base_link()},
            {"tip_link", r.chain.tip_link()},
            {"joints", joints}}},
          {"task_workspace_m",
           {{"min", to_vector(r.workspace_min)},
            {"max", to_vector(r.workspace_max)}}},
          {"sample_margin_m", r.sample_margin_m},
          {"sample_ranges_deg", ranges}};
}

// Equal within a part in a million (the file's decimal round trip).
bool close(const json& a, const json& b) {
  if (a.is_number() && b.is_number())
    return std::abs(a.get<double>() - b.get<double>())
           <= 1e-6 * std::max(1.0, std::abs(b.get<double>()));
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size())
      return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!close(a[i], b[i]))
        return false;
    return true;
  }
  if (a.is_object() && b.is_object()) {
    if (a.size() != b.size())
      return false;
    for (const auto& [k, v] : a.items())
      if (!b.contains(k) || !close(v, b[k]))
        return false;
    return true;
  }
  return a == b;
}

std::string compact(const json& j) {
  std::string s = j.dump();
  return s.size() > 120 ? s.substr(0, 117) + "..." : s;
}

} // namespace

void save_model(const neural::mlp& net, const robot_config& robot_cfg,
                const neural::train_report& r, const std::string& path) {
  const std::string& robot = robot_cfg.name;
  json layers = json::array();
  for (std::size_t l = 0; l < net.layers(); ++l) {
    json W = json::array();
    for (Eigen::Index i = 0; i < net.W[l].rows(); ++i)
      W.push_back(to_json(net.W[l].row(i).transpose()));
    layers.push_back({{"W", W}, {"b", to_json(net.b[l])}});
  }
  json doc = {
    {"format", model_format},
    {"version", 1},
    {"robot", robot},
    {"sizes", net.sizes()},
    {"activation", "tanh"},
    {"output", "linear"},
    {"units", {{"input", "rad"}, {"output", "m"}}},
    {"in_mean", to_json(net.in_mean)},
    {"in_scale", to_json(net.in_scale)},
    {"out_mean", to_json(net.out_mean)},
    {"out_scale", to_json(net.out_scale)},
    {"layers", layers},
    {"trained_for", binding_of(robot_cfg)},
    {"training",
     {{"train_samples", r.train_samples},
      {"validation_samples", r.validation_samples},
      {"train_rms_mm", r.train_rms * 1e3},
      {"validation_rms_mm", r.val_rms * 1e3},
      {"validation_p95_mm", r.val_p95 * 1e3},
      {"validation_max_mm", r.val_max * 1e3},
      {"adam_epochs", r.adam_epochs},
      {"lbfgs_iterations", r.lbfgs_iterations},
      {"planned_adam_epochs", r.planned_adam_epochs},
      {"planned_lbfgs_iterations", r.planned_lbfgs_iterations},
      {"seconds", r.seconds},
      {"stop_reason", r.stop_reason},
      {"converge_fraction", r.converge_fraction},
      {"converge_window", r.converge_window},
      {"window_gain", r.window_gain},
      {"adam_lr_cuts", r.adam_lr_cuts},
      {"adam_converged", r.adam_converged},
      {"cut_by_time", r.cut_by_time},
      {"threads", r.threads}}},
  };
  if (r.cut_by_time) {
    doc["training"]["max_seconds"] = r.max_seconds;
    doc["training"]["warning"] = neural::cut_warning(r);
  }
  auto sum = fnv1a64_hex(doc.dump());
  doc["checksum"] = "fnv1a64:" + sum;
  write_file_atomically(path, doc.dump(1) + "\n");
}

neural::mlp load_model(const std::string& path, std::string* robot) {
  auto text = read_file(path);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error("model '" + path + "' is corrupt: not valid JSON ("
                             + e.what() + ")");
  }
  if (!doc.is_object() || doc.value("format", "") != model_format)
    throw std::runtime_error("'" + path
                             + "' is not a darwin body-schema model");
  if (doc.value("version", 0) != 1)
    throw std::runtime_error("model '" + path + "': unsupported version "
                             + std::to_string(doc.value("version", 0)));
  auto stored = doc.value("checksum", "");
  doc.erase("checksum");
  if (stored != "fnv1a64:" + fnv1a64_hex(doc.dump()))
    throw std::runtime_error("model '" + path
                             + "' is corrupt: checksum mismatch");
  try {
    auto sizes = doc.at("sizes").get<std::vector<int>>();
    neural::mlp net{sizes};
    auto& layers = doc.at("layers");
    if (layers.size() != net.layers())
      throw std::runtime_error("wrong number of layers");
    for (std::size_t l = 0; l < net.layers(); ++l) {
      auto& W = layers[l].at("W");
      if (static_cast<Eigen::Index>(W.size()) != net.W[l].rows())
        throw std::runtime_error("layer " + std::to_string(l) + ": wrong rows");
      for (Eigen::Index i = 0; i < net.W[l].rows(); ++i) {
        auto row = W[static_cast<std::size_t>(i)].get<std::vector<double>>();
        if (static_cast<Eigen::Index>(row.size()) != net.W[l].cols())
          throw std::runtime_error("layer " + std::to_string(l)
                                   + ": wrong columns");
        for (Eigen::Index k = 0; k < net.W[l].cols(); ++k)
          net.W[l](i, k) = row[static_cast<std::size_t>(k)];
      }
      net.b[l] = vector_field(layers[l], "b", net.W[l].rows(), path);
    }
    net.in_mean = vector_field(doc, "in_mean", net.inputs(), path);
    net.in_scale = vector_field(doc, "in_scale", net.inputs(), path);
    net.out_mean = vector_field(doc, "out_mean", net.outputs(), path);
    net.out_scale = vector_field(doc, "out_scale", net.outputs(), path);
    if (robot)
      *robot = doc.value("robot", "");
    return net;
  } catch (const json::exception& e) {
    throw std::runtime_error("model '" + path + "' is malformed: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("model '" + path + "' is malformed: " + e.what());
  }
}

std::string arm_difference(const robot_config& robot,
                           const std::string& robot_arg,
                           const robot_config& cell) {
  auto names = [](const robot_config& r) {
    std::string out;
    for (const auto& j : r.chain.joints())
      out += (out.empty() ? "" : ", ") + j.name;
    return out;
  };
  if (names(cell) != names(robot))
    return "the PMP's robot " + robot.name + " (" + robot_arg + ") has "
           + std::to_string(robot.chain.dof()) + " joints (" + names(robot)
           + ") but robot_io's, the cell's " + cell.name + " (" + cell.directory
           + "), has " + std::to_string(cell.chain.dof()) + " (" + names(cell)
           + "): a node must plan for the arm it drives";
  if (chain_digest(cell.chain) != chain_digest(robot.chain))
    return "the PMP's robot " + robot.name + " (" + robot_arg
           + ") has the joints of robot_io's, the cell's " + cell.name + " ("
           + cell.directory
           + "), but another kinematics (its URDF's frames, axes or limits "
             "differ): a node must plan for the arm it drives";
  return {};
}

neural::mlp load_model_for(const robot_config& robot, const std::string& path) {
  std::string model_robot;
  auto net = load_model(path, &model_robot);
  // A shipped robot goes by its name; any other by its directory.
  const std::filesystem::path dir{robot.directory};
  const std::string arg =
    dir.filename() == robot.name && dir.parent_path().filename() == "robots"
      ? robot.name
      : robot.directory;
  const std::string retrain = "retrain it: darwin body-schema regenerate "
                              "--robot "
                              + arg + " (or generate + train --out " + path
                              + ")";
  auto refuse = [&](const std::string& what) {
    throw model_mismatch("model '" + path + "' " + what + "; " + retrain);
  };
  if (!model_robot.empty() && model_robot != robot.name)
    refuse("is for robot '" + model_robot + "', not '" + robot.name + "'");
  // load_model checked the file; read what it was trained for.
  const json doc = json::parse(read_file(path));
  if (!doc.contains("trained_for"))
    refuse("does not record what it was trained for (the chain, the "
           "workspace, the sample ranges): it predates models bound to their "
           "robot");
  const json& had = doc["trained_for"];
  const json now = binding_of(robot);
  std::vector<int> sizes{static_cast<int>(robot.chain.dof())};
  sizes.insert(sizes.end(), robot.hidden.begin(), robot.hidden.end());
  sizes.push_back(3);
  if (net.sizes() != sizes)
    refuse("is a network of sizes " + json(net.sizes()).dump()
           + " but robot.json's chain and network.hidden make "
           + json(sizes).dump()
           + " (train --hidden must match "
             "network.hidden)");
  std::vector<std::string> changed;
  const json &hc = had.value("chain", json::object()), &nc = now["chain"];
  if (hc.value("joints", json()) != nc["joints"])
    changed.push_back("the chain's joints (trained for "
                      + compact(hc.value("joints", json())) + ", now "
                      + compact(nc["joints"]) + ")");
  else if (hc.value("base_link", json()) != nc["base_link"]
           || hc.value("tip_link", json()) != nc["tip_link"])
    changed.push_back("the chain's links (trained for "
                      + hc.value("base_link", std::string{}) + " -> "
                      + hc.value("tip_link", std::string{}) + ", now "
                      + nc["base_link"].get<std::string>() + " -> "
                      + nc["tip_link"].get<std::string>() + ")");
  else if (hc.value("digest", json()) != nc["digest"])
    changed.push_back("the URDF's kinematics (joint frames, axes or limits "
                      "of the same joints)");
  for (const char* k :
       {"task_workspace_m", "sample_margin_m", "sample_ranges_deg"})
    if (!had.contains(k) || !close(had[k], now[k]))
      changed.push_back(std::string(k) + " (trained for "
                        + compact(had.value(k, json())) + ", now "
                        + compact(now[k]) + ")");
  if (!changed.empty()) {
    std::string list;
    for (const auto& c : changed)
      list += (list.empty() ? "" : "; ") + c;
    refuse("was trained for another " + robot.name + ": " + list);
  }
  return net;
}

model_errors evaluate_model(const neural::mlp& net, const body_samples& s) {
  if (s.q.rows() != net.inputs())
    throw std::runtime_error("samples have " + std::to_string(s.q.rows())
                             + " joints, the model "
                             + std::to_string(net.inputs()));
  auto e = neural::errors(net, s.q, s.x);
  model_errors out;
  out.samples = static_cast<std::size_t>(e.size());
  if (e.size() == 0)
    return out;
  std::vector<double> v(e.data(), e.data() + e.size());
  std::sort(v.begin(), v.end());
  out.rms_mm = std::sqrt(e.squaredNorm() / e.size()) * 1e3;
  out.mean_mm = e.mean() * 1e3;
  out.p95_mm = v[static_cast<std::size_t>(0.95 * (v.size() - 1))] * 1e3;
  out.max_mm = v.back() * 1e3;
  return out;
}

std::pair<body_samples, body_samples>
split_by_workspace(const robot_config& robot, const body_samples& s) {
  std::vector<Eigen::Index> in_task, in_margin;
  for (Eigen::Index i = 0; i < s.x.cols(); ++i)
    (robot.in_task_workspace(s.x.col(i)) ? in_task : in_margin).push_back(i);
  auto pick = [&](const std::vector<Eigen::Index>& idx) {
    body_samples out;
    out.robot = s.robot;
    out.q.resize(s.q.rows(), static_cast<Eigen::Index>(idx.size()));
    out.x.resize(3, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) {
      out.q.col(static_cast<Eigen::Index>(k)) = s.q.col(idx[k]);
      out.x.col(static_cast<Eigen::Index>(k)) = s.x.col(idx[k]);
    }
    return out;
  };
  return {pick(in_task), pick(in_margin)};
}

} // namespace darwin::io
