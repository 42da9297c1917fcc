#pragma once
/// @file
/// What a gripper reports, whichever robot carries it (the simulated
/// cell's, a controller's): its sensors, and what an opening let go.

#include <string>
#include <vector>

namespace darwin::io {

/// What the gripper's sensors say.
struct gripper_reading {
  double opening_m = 0; ///< finger opening
  double current_a = 0; ///< motor current: rises when fingers meet an object
  bool holding = false;
  std::string object;
  std::vector<double> joints_rad; ///< finger joints (iCub hand), else empty
};

/// What happened when the gripper opened.
struct release_outcome {
  enum class kind { nothing, dropped, inserted } what = kind::nothing;
  std::string object, holder;
  int hole = -1;
  double sideways_error_m = 0; ///< to the nearest hole, in its plane
  double height_m = 0;         ///< tip above that hole's entry
  double angle_rad = 0;
};

/// A grip command's answer: the sensors after it and, for an open that let
/// something go, what happened to it.
struct grip_result {
  gripper_reading reading;
  release_outcome released;
};

} // namespace darwin::io
