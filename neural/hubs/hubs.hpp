#pragma once
/// @file
/// The observer's hubs (docs/memory_and_hubs.md, Hubs, manual 7.3.1): words to
/// the action hub (verbs) and through the word map to the object hub (nouns),
/// vision's colour and shape descriptors through their maps to the same
/// object hub, retro-activation between maps and hub, and the body hub's
/// map to the action hub that proposes explorative actions.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "neural/hubs/som.hpp"
#include "neural/hubs/word_encoding.hpp"

namespace darwin::neural {

/// What the hubs are taught: the proto-language and the objects.
struct vocabulary {
  struct verb {
    std::string word;
    int action = 0; ///< action-hub slot 0-11
  };
  struct noun {
    std::string word;
    Eigen::Vector3d colour{0, 0, 0}; ///< RGB 0-255, as vision measures it
    Eigen::Vector3d shape{0, 0, 0};  ///< vision's shape descriptor
    std::vector<int> hub;            ///< its object-hub neurons (0-35)
  };
  /// A body-hub state and the actions worth trying when it is reached.
  struct exploration {
    std::vector<int> body;
    std::vector<int> actions;
  };
  /// A named body-hub state: how a primitive ended ("reach_ok",
  /// "grasp_fail", ...), the units the observer writes after its action.
  struct body_state {
    std::string name;
    std::vector<int> units; ///< body-hub neurons (0-41), ascending
  };
  std::vector<verb> verbs;
  std::vector<noun> nouns;
  std::vector<exploration> explore;
  std::vector<body_state> body; ///< disjoint; not part of the hub maps
};

/// Throws std::invalid_argument naming the problem (duplicate words, slots
/// out of range, overlapping hub codes, unencodable words, body states
/// named twice, off the body hub or sharing a unit).
void validate(const vocabulary& v);

/// An object the hubs settled on, with how strongly.
struct object_match {
  int noun = -1; ///< index into the vocabulary's nouns
  std::string word;
  std::vector<int> hub; ///< its object-hub neurons
  double activity = 0;  ///< the winner's hub activity (1: the maximum)
  double margin = 0;    ///< winner minus runner-up, share of the maximum
};

class hubs {
public:
  static constexpr int colour_neurons = 30, word_neurons = 30,
                       shape_neurons = 30, object_neurons = 42,
                       action_neurons = 12, body_neurons = 42;
  static constexpr int map_size = colour_neurons + word_neurons + shape_neurons;

  hubs() = default;
  /// Learns every map and hub from `v` (seeded, deterministic).
  explicit hubs(vocabulary v, uint64_t seed = 1);

  /// The learnt weights, as persisted.
  struct weights {
    Eigen::MatrixXd word, colour, shape, action, object, body_action;
  };
  /// Hubs from weights learnt earlier; throws std::invalid_argument for
  /// weights of the wrong shape.
  hubs(vocabulary v, const weights& w);

  const vocabulary& words() const { return vocab_; }

  /// The action hub's activity for a word (W_AP * stimulus, cosine).
  Eigen::VectorXd action_hub(const std::string& word) const;
  /// The verb's action slot; throws std::invalid_argument when no verb
  /// responds above `accept` (names the closest one).
  int verb(const std::string& word, double accept = 0.75) const;

  /// The 90 map activities [colour | word | shape] for a word alone, for
  /// vision's descriptors alone, or both.
  Eigen::VectorXd maps_from_word(const std::string& word) const;
  Eigen::VectorXd maps_from_vision(const Eigen::Vector3d& colour,
                                   const Eigen::Vector3d& shape) const;

  /// Retro-activation: relaxes maps and object hub from `maps` and reads
  /// the winning object. Throws std::invalid_argument when nothing wins.
  object_match object(const Eigen::VectorXd& maps) const;
  /// The noun's object (word map -> object hub); the top-down half of the
  /// relaxation fills in the colour and shape maps it expects.
  object_match noun(const std::string& word) const;

  /// The explorative actions for a body-hub state: action-hub units above
  /// half the maximum of W_body_to_action * body (empty when none).
  std::vector<int> explorative_actions(const std::vector<int>& body) const;

  // The learnt weights (persisted with the memory).
  som word_map, colour_map, shape_map;
  Eigen::MatrixXd W_action;      ///< 12 x 120
  Eigen::MatrixXd W_object;      ///< 42 x 90
  Eigen::MatrixXd W_body_action; ///< 12 x 42

private:
  vocabulary vocab_;
  word_encoder encoder_;
};

} // namespace darwin::neural
