#include "neural/hubs/hubs.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

namespace darwin::neural {

namespace {

std::string lower(std::string s) {
  for (auto& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

} // namespace

void validate(const vocabulary& v) {
  word_encoder enc;
  std::set<std::string> words;
  for (const auto& x : v.verbs) {
    if (x.action < 0 || x.action >= hubs::action_neurons)
      throw std::invalid_argument("verb '" + x.word + "': action slot "
                                  + std::to_string(x.action) + " is not 0-11");
    if (!words.insert(lower(x.word)).second)
      throw std::invalid_argument("word '" + x.word + "' appears twice");
    enc.active_units(x.word); // throws unencodable_word
  }
  std::set<int> used;
  for (const auto& n : v.nouns) {
    if (!words.insert(lower(n.word)).second)
      throw std::invalid_argument("word '" + n.word + "' appears twice");
    enc.active_units(n.word);
    if (n.hub.empty())
      throw std::invalid_argument("noun '" + n.word
                                  + "' has no object-hub neurons");
    for (int j : n.hub) {
      if (j < 0 || j >= hubs::object_neurons)
        throw std::invalid_argument("noun '" + n.word + "': hub neuron "
                                    + std::to_string(j) + " is not 0-41");
      if (!used.insert(j).second)
        throw std::invalid_argument("noun '" + n.word + "': hub neuron "
                                    + std::to_string(j)
                                    + " already codes another noun");
    }
  }
  for (const auto& e : v.explore) {
    for (int j : e.body)
      if (j < 0 || j >= hubs::body_neurons)
        throw std::invalid_argument("exploration: body neuron "
                                    + std::to_string(j) + " is not 0-41");
    for (int a : e.actions)
      if (a < 0 || a >= hubs::action_neurons)
        throw std::invalid_argument("exploration: action " + std::to_string(a)
                                    + " is not 0-11");
  }
  std::set<std::string> states;
  std::map<int, std::string> body_used;
  for (const auto& b : v.body) {
    if (!states.insert(b.name).second)
      throw std::invalid_argument("body state '" + b.name + "' appears twice");
    if (b.units.empty())
      throw std::invalid_argument("body state '" + b.name + "' has no units");
    for (int j : b.units) {
      if (j < 0 || j >= hubs::body_neurons)
        throw std::invalid_argument("body state '" + b.name + "': neuron "
                                    + std::to_string(j) + " is not 0-41");
      auto [at, fresh] = body_used.emplace(j, b.name);
      if (!fresh)
        throw std::invalid_argument("body state '" + b.name + "': neuron "
                                    + std::to_string(j) + " already codes '"
                                    + at->second + "'");
    }
  }
}

hubs::hubs(vocabulary v, uint64_t seed)
  : vocab_(std::move(v)) {
  validate(vocab_);
  const int stim = static_cast<int>(encoder_.size());
  // Verbs: a row of W_AP per slot, the normalised stimulus of its verbs.
  W_action = Eigen::MatrixXd::Zero(action_neurons, stim);
  for (const auto& x : vocab_.verbs)
    W_action.row(x.action) += encoder_.encode(x.word).transpose();
  for (Eigen::Index a = 0; a < W_action.rows(); ++a)
    if (W_action.row(a).norm() > 0)
      W_action.row(a).normalize();
  // The property maps learn the nouns' words, colours and shapes.
  word_map = som(word_neurons, stim, {5.64, 0.25, 0.03});
  colour_map = som(colour_neurons, 3, {1, 40, 0.035});
  shape_map = som(shape_neurons, 3, {1, 40, 0.035});
  std::vector<Eigen::VectorXd> ws, cs, ss;
  for (const auto& n : vocab_.nouns) {
    ws.push_back(encoder_.encode(n.word));
    cs.push_back(n.colour);
    ss.push_back(n.shape);
  }
  if (!ws.empty()) {
    kohonen_options o;
    o.seed = seed;
    word_map.train(ws, o);
    o.seed = seed + 1;
    colour_map.train(cs, o);
    o.seed = seed + 2;
    shape_map.train(ss, o);
  }
  // The object hub: each noun's hub neurons learn (Hebb) the map pattern
  // the noun evokes in all three maps.
  W_object = Eigen::MatrixXd::Zero(object_neurons, map_size);
  for (std::size_t k = 0; k < vocab_.nouns.size(); ++k) {
    const auto& n = vocab_.nouns[k];
    Eigen::VectorXd x(map_size);
    x << colour_map.activate(n.colour), word_map.activate(ws[k]),
      shape_map.activate(n.shape);
    x.normalize();
    for (int j : n.hub)
      W_object.row(j) = x.transpose();
  }
  // Body -> action: Hebbian pairs from the exploration table.
  W_body_action = Eigen::MatrixXd::Zero(action_neurons, body_neurons);
  for (const auto& e : vocab_.explore)
    for (int a : e.actions)
      for (int j : e.body)
        W_body_action(a, j) += 1;
}

hubs::hubs(vocabulary v, const weights& w)
  : vocab_(std::move(v)) {
  validate(vocab_);
  auto need = [](const Eigen::MatrixXd& m, Eigen::Index r, Eigen::Index c,
                 const char* what) {
    if (m.rows() != r || m.cols() != c)
      throw std::invalid_argument(
        std::string(what) + " is " + std::to_string(m.rows()) + "x"
        + std::to_string(m.cols()) + ", expected " + std::to_string(r) + "x"
        + std::to_string(c));
  };
  const auto stim = static_cast<Eigen::Index>(encoder_.size());
  need(w.word, word_neurons, stim, "word map");
  need(w.colour, colour_neurons, 3, "colour map");
  need(w.shape, shape_neurons, 3, "shape map");
  need(w.action, action_neurons, stim, "W_action");
  need(w.object, object_neurons, map_size, "W_object");
  need(w.body_action, action_neurons, body_neurons, "W_body_action");
  word_map = som(word_neurons, static_cast<int>(stim), {5.64, 0.25, 0.03});
  colour_map = som(colour_neurons, 3, {1, 40, 0.035});
  shape_map = som(shape_neurons, 3, {1, 40, 0.035});
  word_map.W = w.word;
  colour_map.W = w.colour;
  shape_map.W = w.shape;
  W_action = w.action;
  W_object = w.object;
  W_body_action = w.body_action;
}

Eigen::VectorXd hubs::action_hub(const std::string& word) const {
  Eigen::VectorXd s = encoder_.encode(word);
  return W_action * s / s.norm();
}

int hubs::verb(const std::string& word, double accept) const {
  auto a = action_hub(word);
  Eigen::Index best = 0;
  const double mx = a.maxCoeff(&best);
  if (mx < accept) {
    std::string closest = "?";
    for (const auto& v : vocab_.verbs)
      if (v.action == best)
        closest = v.word;
    throw std::invalid_argument(
      "'" + word + "' is not a verb I know (closest: '" + closest
      + "', response " + std::to_string(mx).substr(0, 4) + ")");
  }
  return static_cast<int>(best);
}

Eigen::VectorXd hubs::maps_from_word(const std::string& word) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(map_size);
  x.segment(colour_neurons, word_neurons) =
    word_map.activate(encoder_.encode(word));
  return x;
}

Eigen::VectorXd hubs::maps_from_vision(const Eigen::Vector3d& colour,
                                       const Eigen::Vector3d& shape) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(map_size);
  x.head(colour_neurons) = colour_map.activate(colour);
  x.tail(shape_neurons) = shape_map.activate(shape);
  return x;
}

object_match hubs::object(const Eigen::VectorXd& maps) const {
  Eigen::VectorXd h = relax(W_object, maps);
  if (h.maxCoeff() > 0)
    h /= h.maxCoeff();
  // The object is the noun whose hub neurons hold the most activity.
  object_match best, second;
  for (std::size_t k = 0; k < vocab_.nouns.size(); ++k) {
    double act = 0;
    for (int j : vocab_.nouns[k].hub)
      act = std::max(act, h[j]);
    if (act > best.activity) {
      second = best;
      best = {static_cast<int>(k), vocab_.nouns[k].word, vocab_.nouns[k].hub,
              act, 0};
    } else if (act > second.activity) {
      second.activity = act;
    }
  }
  if (best.noun < 0 || best.activity <= 0)
    throw std::invalid_argument("no object of the vocabulary responds");
  best.margin = best.activity - second.activity;
  return best;
}

object_match hubs::noun(const std::string& word) const {
  auto m = object(maps_from_word(word));
  // The word map generalises; a noun must still be close to one it knows.
  const auto& known = vocab_.nouns[static_cast<std::size_t>(m.noun)].word;
  Eigen::VectorXd s = encoder_.encode(word), k = encoder_.encode(known);
  const double cos = s.dot(k) / (s.norm() * k.norm());
  if (cos < 0.75)
    throw std::invalid_argument("'" + word
                                + "' is not an object I know "
                                  "(closest: '"
                                + known + "')");
  return m;
}

std::vector<int> hubs::explorative_actions(const std::vector<int>& body) const {
  Eigen::VectorXd b = Eigen::VectorXd::Zero(body_neurons);
  for (int j : body) {
    if (j < 0 || j >= body_neurons)
      throw std::invalid_argument("body neuron " + std::to_string(j)
                                  + " is not 0-41");
    b[j] = 1;
  }
  Eigen::VectorXd y = W_body_action * b;
  const double mx = y.maxCoeff();
  std::vector<int> out;
  if (mx <= 0)
    return out;
  for (Eigen::Index a = 0; a < y.size(); ++a)
    if (y[a] > 0.5 * mx)
      out.push_back(static_cast<int>(a));
  return out;
}

} // namespace darwin::neural
