#include "io/hubs/vocabulary_file.hpp"

#include <algorithm>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin::io {

using json = nlohmann::json;

neural::vocabulary load_vocabulary(const std::string& path) {
  auto text = read_file(path);
  neural::vocabulary v;
  try {
    auto doc = json::parse(text);
    for (const auto& x : doc.at("verbs"))
      v.verbs.push_back(
        {x.at("word").get<std::string>(), x.at("action").get<int>()});
    for (const auto& x : doc.at("nouns")) {
      neural::vocabulary::noun n;
      n.word = x.at("word").get<std::string>();
      auto c = x.at("colour").get<std::vector<double>>();
      auto s = x.at("shape").get<std::vector<double>>();
      if (c.size() != 3 || s.size() != 3)
        throw std::invalid_argument("noun '" + n.word
                                    + "': colour and shape take 3 numbers");
      n.colour = {c[0], c[1], c[2]};
      n.shape = {s[0], s[1], s[2]};
      n.hub = x.at("hub").get<std::vector<int>>();
      v.nouns.push_back(std::move(n));
    }
    for (const auto& x : doc.value("explore", json::array()))
      v.explore.push_back({x.at("body").get<std::vector<int>>(),
                           x.at("actions").get<std::vector<int>>()});
    for (const auto& x : doc.value("body", json::array())) {
      auto units = x.at("units").get<std::vector<int>>();
      std::sort(units.begin(), units.end());
      v.body.push_back({x.at("state").get<std::string>(), std::move(units)});
    }
    neural::validate(v);
  } catch (const json::exception& e) {
    throw std::runtime_error("vocabulary '" + path + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("vocabulary '" + path + "': " + e.what());
  }
  return v;
}

std::string default_vocabulary_path() {
  return config_directory() + "/hubs/vocabulary.json";
}

} // namespace darwin::io
