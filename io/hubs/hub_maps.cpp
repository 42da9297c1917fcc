#include "io/hubs/hub_maps.hpp"

#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"

namespace darwin::io {

using json = nlohmann::json;

namespace {

json vocabulary_json(const neural::vocabulary& v) {
  json d;
  for (const auto& x : v.verbs)
    d["verbs"].push_back({x.word, x.action});
  for (const auto& n : v.nouns)
    d["nouns"].push_back({n.word,
                          {n.colour[0], n.colour[1], n.colour[2]},
                          {n.shape[0], n.shape[1], n.shape[2]},
                          n.hub});
  for (const auto& e : v.explore)
    d["explore"].push_back({e.body, e.actions});
  return d;
}

json matrix_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> r(static_cast<std::size_t>(m.cols()));
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      r[static_cast<std::size_t>(j)] = m(i, j);
    rows.push_back(std::move(r));
  }
  return rows;
}

Eigen::MatrixXd matrix_of(const json& rows) {
  const auto r = static_cast<Eigen::Index>(rows.size());
  const auto c = r == 0 ? 0 : static_cast<Eigen::Index>(rows[0].size());
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i) {
    auto row = rows[static_cast<std::size_t>(i)].get<std::vector<double>>();
    if (static_cast<Eigen::Index>(row.size()) != c)
      throw std::invalid_argument("ragged matrix");
    for (Eigen::Index j = 0; j < c; ++j)
      m(i, j) = row[static_cast<std::size_t>(j)];
  }
  return m;
}

} // namespace

std::string fingerprint(const neural::vocabulary& v) {
  return "fnv1a64:" + fnv1a64_hex(vocabulary_json(v).dump());
}

void save_hub_maps(const neural::hubs& h, const std::string& path) {
  json d;
  d["format"] = "darwin-hub-maps";
  d["format_version"] = 1;
  d["vocabulary"] = fingerprint(h.words());
  d["word_map"] = matrix_json(h.word_map.W);
  d["colour_map"] = matrix_json(h.colour_map.W);
  d["shape_map"] = matrix_json(h.shape_map.W);
  d["W_action"] = matrix_json(h.W_action);
  d["W_object"] = matrix_json(h.W_object);
  d["W_body_action"] = matrix_json(h.W_body_action);
  d["checksum"] = "fnv1a64:" + fnv1a64_hex(d.dump());
  write_file_atomically(path, d.dump() + "\n");
}

neural::hubs load_hub_maps(const std::string& path,
                           const neural::vocabulary& v) {
  json d;
  try {
    d = json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw std::runtime_error(
      "hub maps '" + path + "' are corrupt: not valid JSON (" + e.what() + ")");
  }
  if (!d.is_object() || d.value("format", "") != "darwin-hub-maps")
    throw std::runtime_error("'" + path + "' holds no darwin hub maps");
  auto stored = d.value("checksum", "");
  d.erase("checksum");
  if (stored != "fnv1a64:" + fnv1a64_hex(d.dump()))
    throw std::runtime_error("hub maps '" + path
                             + "' are corrupt: checksum mismatch");
  if (d.value("vocabulary", "") != fingerprint(v))
    throw std::runtime_error("hub maps '" + path
                             + "' were learnt from another vocabulary");
  try {
    neural::hubs::weights w{
      matrix_of(d.at("word_map")),  matrix_of(d.at("colour_map")),
      matrix_of(d.at("shape_map")), matrix_of(d.at("W_action")),
      matrix_of(d.at("W_object")),  matrix_of(d.at("W_body_action"))};
    return neural::hubs(v, w);
  } catch (const std::exception& e) {
    throw std::runtime_error("hub maps '" + path + "': " + e.what());
  }
}

neural::hubs load_or_learn_hubs(const std::string& path,
                                const neural::vocabulary& v, bool* learnt) {
  if (std::filesystem::exists(path)) {
    try {
      auto h = load_hub_maps(path, v);
      if (learnt != nullptr)
        *learnt = false;
      return h;
    } catch (const std::runtime_error& e) {
      // Maps of another vocabulary are relearnt; damaged ones are an error
      // the user must see.
      if (std::string(e.what()).find("another vocabulary") == std::string::npos)
        throw;
    }
  }
  neural::hubs h(v);
  save_hub_maps(h, path);
  if (learnt != nullptr)
    *learnt = true;
  return h;
}

} // namespace darwin::io
