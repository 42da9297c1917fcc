#pragma once
/// @file
/// Forward kinematics and the geometric Jacobian of a serial chain read from
/// a URDF file (urdfdom). Units: m, rad; frames: the chain's base link.

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace darwin::io {

/// A URDF that cannot be used: missing, malformed, or without the chain.
class kinematics_error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// One movable joint of the chain.
struct chain_joint {
  enum kind_t { revolute, prismatic };
  std::string name;
  kind_t kind = revolute;
  /// The joint frame in the previous joint's moved frame (fixed joints
  /// between the two are folded in).
  Eigen::Isometry3d X_prev_joint = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(); ///< unit, joint frame
  double lower = 0, upper = 0;                     ///< rad or m
  double velocity = 0;                             ///< rad/s or m/s, 0: none
  double effort = 0;                               ///< N m or N, 0: none
};

/// The chain a URDF most likely means, for a draft: its root link as the
/// base, and as the tip the leaf link with the most movable joints above
/// it. Throws kinematics_error when two leaves tie (a hand with fingers, two
/// arms), naming them so --tip can choose.
struct urdf_chain_guess {
  std::string robot, base, tip;
};
urdf_chain_guess guess_chain(const std::string& urdf_path);

/// The serial chain from `base` to `tip` of a URDF robot.
class serial_chain {
public:
  /// Reads `path`; throws kinematics_error naming the file and the problem.
  static serial_chain from_urdf_file(const std::string& path,
                                     const std::string& base,
                                     const std::string& tip);

  /// Parses URDF text; `source` names it in error messages.
  static serial_chain from_urdf_string(const std::string& xml,
                                       const std::string& base,
                                       const std::string& tip,
                                       const std::string& source = "<string>");

  const std::string& robot_name() const noexcept { return robot_; }
  const std::string& base_link() const noexcept { return base_; }
  const std::string& tip_link() const noexcept { return tip_; }
  std::size_t dof() const noexcept { return joints_.size(); }
  const std::vector<chain_joint>& joints() const noexcept { return joints_; }
  Eigen::VectorXd lower_limits() const;
  Eigen::VectorXd upper_limits() const;

  /// X_base_tip for joint values `q` (size dof()).
  Eigen::Isometry3d forward(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// Tip position in the base frame.
  Eigen::Vector3d position(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// Geometric Jacobian of the tip in the base frame: rows 0-2 linear
  /// velocity, rows 3-5 angular velocity; dof() columns.
  Eigen::Matrix<double, 6, Eigen::Dynamic>
  jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// The fixed transform from the last joint's moved frame to the tip.
  const Eigen::Isometry3d& tip_offset() const noexcept { return X_last_tip_; }

  /// True if every joint value is inside its limits (inclusive).
  bool within_limits(const Eigen::Ref<const Eigen::VectorXd>& q) const;

private:
  void check_size(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  std::string robot_, base_, tip_;
  std::vector<chain_joint> joints_;
  /// Base link to the first joint is in joints_[0].X_prev_joint; this is
  /// the last joint's moved frame to the tip link.
  Eigen::Isometry3d X_last_tip_ = Eigen::Isometry3d::Identity();
};

} // namespace darwin::io
