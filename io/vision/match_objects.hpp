#pragma once
/// @file
/// The OPC's bookkeeping (manual 7.3: the object property collector): which
/// object of a new look is which known one. Pure, so it is tested alone.
///
/// Rules, in order: (1) a sighting within `same_m` of a known object of its
/// class not matched yet (the nearest) is that object, and it "moved" when
/// more than `moved_m` away; (2) per class, a known object still unmatched
/// and a sighting still unmatched pair up however far apart, as an object
/// that moved further (the fuse carried by the gripper keeps its id); (3)
/// a sighting still unmatched takes back the id of an object of its class
/// that vanished earlier (`lost`; the nearest), "reappeared" (a fuse the
/// pads hid while carried, seen again in the stand); (4) the sightings left
/// "appeared" with a new id CLASS#N (N counting up per class), the known
/// objects left "vanished" (and are added to `lost`).

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace darwin::io {

struct sighting {
  std::string id; ///< known objects: their id; new sightings: ""
  std::string object_class;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

struct match_options {
  double same_m = 0.05;   ///< rule 1's radius
  double moved_m = 0.005; ///< closer than this is "not moved"
};

struct match_result {
  std::vector<std::string> ids; ///< per sighting, in their order
  std::vector<std::string>
    events; ///< "moved fuse#1 12.0 mm", "appeared stan#2", "vanished fbox#1",
            ///< "reappeared fuse#1 125.0 mm from where it vanished"
};

/// `counters`: the last N used per class, updated for new ids; `lost`
/// (when given): the objects that vanished and were not seen since, with
/// where they were last, updated.
match_result match_objects(const std::vector<sighting>& known,
                           const std::vector<sighting>& seen,
                           std::map<std::string, int>& counters,
                           const match_options& o = {},
                           std::vector<sighting>* lost = nullptr);

} // namespace darwin::io
