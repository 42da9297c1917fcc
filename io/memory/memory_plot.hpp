#pragma once
/// @file
/// Pictures of the episodic memory (PNG, OpenCV): an episode sheet with
/// its rows labelled by their meaning, a cue next to what it recalled, and
/// the connectivity matrix (the manual's figure 21).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace darwin::io {

/// The 20 x 50 sheet of `active`: payload columns 0-41 white/black, tag
/// columns 42-49 tinted, each row labelled ("4 action", "6 root goal"...).
void plot_episode(const std::vector<int>& active, const std::string& title,
                  const std::string& png);

/// Cue | recalled | stored side by side; in the recalled sheet a unit the
/// stored episode lacks is orange, a missing one red.
void plot_recall(const std::vector<int>& cue, const std::vector<int>& recalled,
                 const std::vector<int>& stored, const std::string& title,
                 const std::string& png);

/// T as a 1000 x 1000 image (ones dark), row boundaries of the sheet every
/// 50 neurons.
void plot_connectivity(const Eigen::MatrixXf& T, const std::string& title,
                       const std::string& png);

} // namespace darwin::io
