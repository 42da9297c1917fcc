#pragma once
/// @file
/// Body-schema data and models: sampling joint configurations with their
/// tip positions, sample files, the original's Proximal/Distal text files,
/// and the weights file of a trained network.
///
/// Sample file (".samples"): one line of JSON header, then `samples` rows
/// of `joints + 3` little-endian float64 (q in rad, then x y z in m). The
/// header's "checksum" is the FNV-1a 64 of the binary payload.
///
/// Weights file (".json"): {"format": "darwin-body-schema", "version": 1,
/// "robot", "sizes", "activation": "tanh", "output": "linear", "units":
/// {"input": "rad", "output": "m"}, "in_mean", "in_scale", "out_mean",
/// "out_scale", "layers": [{"W": rows, "b"}...], "training": {...},
/// "checksum": "fnv1a64:<hex>"}, where the checksum covers the compact
/// dump of every other field. Written atomically.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "io/robot/robot_config.hpp"
#include "neural/mlp/mlp.hpp"
#include "neural/mlp/train.hpp"

namespace darwin::io {

/// Joint samples (columns) and their tip positions.
struct body_samples {
  std::string robot;
  Eigen::MatrixXd q; ///< joints x N, rad
  Eigen::MatrixXd x; ///< 3 x N, m
};

enum class sample_space { task, joint };

/// Draws `n` configurations uniformly within the robot's sample ranges
/// (`task`: keeping only those whose tip lies in the trusted box, i.e. the
/// task workspace plus the margin) or within its URDF limits (`joint`).
/// Seeded: the same seed gives the same samples.
body_samples generate_samples(const robot_config& robot, std::size_t n,
                              uint64_t seed, sample_space space);

void save_samples(const body_samples& s, const std::string& path);
/// Throws std::runtime_error on a missing, truncated or corrupt file.
body_samples load_samples(const std::string& path);

/// The original's text files: one configuration per line in `proximal`
/// (joint angles, deg as the original MATLAB scripts used) and one position
/// per line in `distal` (mm).
void export_proximal_distal(const body_samples& s, const std::string& proximal,
                            const std::string& distal);
body_samples import_proximal_distal(const std::string& robot,
                                    const std::string& proximal,
                                    const std::string& distal);

/// Saves a trained network with its training report and what it was
/// trained for (`trained_for`: a digest of the chain's joints and links
/// from base to tip with their names, the task workspace, the sample margin
/// and ranges), atomically.
void save_model(const neural::mlp& net, const robot_config& robot,
                const neural::train_report& report, const std::string& path);

/// Loads a network; refuses a wrong format, version, size or checksum with
/// a clear error (std::runtime_error naming the file). Does not check what
/// it was trained for (load_model_for does).
neural::mlp load_model(const std::string& path, std::string* robot = nullptr);

/// A model trained for another chain, workspace or sample ranges than the
/// robot's, or whose network is not robot.json's network.hidden.
class model_mismatch : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Loads a network (as load_model) and checks it was trained for `robot`
/// as robot.json declares it now; throws model_mismatch naming what changed
/// and the command that retrains.
neural::mlp load_model_for(const robot_config& robot, const std::string& path);

/// The digest of the chain a model is bound to: the joints' names, kinds,
/// frames, axes and limits and the tip's offset, base and tip links
/// ("fnv1a64:<hex>").
std::string chain_digest(const serial_chain& chain);

/// Why a PMP planning for `planned` (given as `planned_arg`) cannot drive
/// `driven`, the cell's robot of the same name: other joints (count or
/// names) or another kinematics (chain digest). Empty when they are the
/// same arm.
std::string arm_difference(const robot_config& planned,
                           const std::string& planned_arg,
                           const robot_config& driven);

/// Held-out error figures of a model against true positions, in mm.
struct model_errors {
  std::size_t samples = 0;
  double rms_mm = 0, p95_mm = 0, max_mm = 0, mean_mm = 0;
};

model_errors evaluate_model(const neural::mlp& net, const body_samples& s);

/// The samples whose tip lies in the robot's task workspace, and the rest
/// (the margin), each in their original order.
std::pair<body_samples, body_samples>
split_by_workspace(const robot_config& robot, const body_samples& s);

/// A PNG of the error over the workspace: the task box seen from above
/// (x-y), each pixel the largest error of the samples below it, colour
/// mapped, with a scale. Returns false if OpenCV cannot write `path`.
bool plot_errors(const neural::mlp& net, const body_samples& s,
                 const robot_config& robot, const std::string& path);

} // namespace darwin::io
