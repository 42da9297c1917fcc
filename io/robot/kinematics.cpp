#include "io/robot/kinematics.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

namespace darwin::io {

namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d{p.position.x, p.position.y, p.position.z};
  X.linear() =
    Eigen::Quaterniond{p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z}
      .normalized()
      .toRotationMatrix();
  return X;
}

std::string list_links(const urdf::ModelInterface& model) {
  std::string s;
  for (auto& kv : model.links_) {
    if (!s.empty())
      s += ", ";
    s += kv.first;
  }
  return s;
}

// A joint whose parent and child are one link (urdfdom accepts it) made
// the walks below loop for ever (#38 S8): refused, named. urdfdom then
// holds the link as its own child (a shared_ptr cycle): the links' child
// lists are cleared before the throw, or the model would leak.
void check_no_self_joint(urdf::ModelInterface& model,
                         const std::string& source) {
  for (const auto& [name, j] : model.joints_)
    if (j && j->parent_link_name == j->child_link_name) {
      for (auto& [link_name, link] : model.links_)
        if (link) {
          link->child_links.clear();
          link->child_joints.clear();
        }
      throw kinematics_error("URDF '" + source + "': joint '" + name
                             + "' has link '" + j->parent_link_name
                             + "' as both its parent and its child");
    }
}

} // namespace

serial_chain serial_chain::from_urdf_file(const std::string& path,
                                          const std::string& base,
                                          const std::string& tip) {
  std::ifstream in{path};
  if (!in)
    throw kinematics_error("cannot read URDF file '" + path + "'");
  std::stringstream buf;
  buf << in.rdbuf();
  return from_urdf_string(buf.str(), base, tip, path);
}

serial_chain serial_chain::from_urdf_string(const std::string& xml,
                                            const std::string& base,
                                            const std::string& tip,
                                            const std::string& source) {
  auto model = urdf::parseURDF(xml);
  if (!model)
    throw kinematics_error("URDF '" + source
                           + "' is malformed: urdfdom could not parse it");
  check_no_self_joint(*model, source);
  auto base_link = model->getLink(base);
  if (!base_link)
    throw kinematics_error("URDF '" + source + "' (robot '" + model->getName()
                           + "') has no link '" + base
                           + "'; its links are: " + list_links(*model));
  auto tip_link = model->getLink(tip);
  if (!tip_link)
    throw kinematics_error("URDF '" + source + "' (robot '" + model->getName()
                           + "') has no link '" + tip
                           + "'; its links are: " + list_links(*model));
  // Walk from the tip up to the base; a serial chain reaches the base.
  std::vector<urdf::JointConstSharedPtr> path;
  for (auto link = tip_link; link->name != base;) {
    auto joint = link->parent_joint;
    if (!joint || !link->getParent() || path.size() > model->links_.size())
      throw kinematics_error("URDF '" + source + "': link '" + tip
                             + "' is not below link '" + base
                             + "', so there is no serial chain from '" + base
                             + "' to '" + tip + "'");
    path.push_back(joint);
    link = link->getParent();
  }
  serial_chain chain;
  chain.robot_ = model->getName();
  chain.base_ = base;
  chain.tip_ = tip;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  for (auto i = path.rbegin(); i != path.rend(); ++i) {
    const auto& j = **i;
    pending = pending * to_isometry(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED)
      continue;
    chain_joint cj;
    cj.name = j.name;
    switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      cj.kind = chain_joint::revolute;
      break;
    case urdf::Joint::PRISMATIC:
      cj.kind = chain_joint::prismatic;
      break;
    default:
      throw kinematics_error("URDF '" + source + "': joint '" + j.name
                             + "' is floating or planar; a serial chain "
                               "has revolute, prismatic or fixed joints");
    }
    cj.X_prev_joint = pending;
    pending = Eigen::Isometry3d::Identity();
    cj.axis = Eigen::Vector3d{j.axis.x, j.axis.y, j.axis.z};
    if (cj.axis.norm() < 1e-9)
      throw kinematics_error("URDF '" + source + "': joint '" + j.name
                             + "' has a zero axis");
    cj.axis.normalize();
    if (j.type == urdf::Joint::CONTINUOUS || !j.limits) {
      cj.lower = -M_PI;
      cj.upper = M_PI;
      if (j.type != urdf::Joint::CONTINUOUS)
        throw kinematics_error("URDF '" + source + "': joint '" + j.name
                               + "' has no <limit>");
    } else {
      cj.lower = j.limits->lower;
      cj.upper = j.limits->upper;
      cj.velocity = j.limits->velocity;
      cj.effort = j.limits->effort;
      if (!(cj.lower < cj.upper))
        throw kinematics_error("URDF '" + source + "': joint '" + j.name
                               + "' has lower limit >= upper limit");
    }
    chain.joints_.push_back(std::move(cj));
  }
  if (chain.joints_.empty())
    throw kinematics_error("URDF '" + source + "': the chain from '" + base
                           + "' to '" + tip + "' has no movable joint");
  chain.X_last_tip_ = pending;
  return chain;
}

urdf_chain_guess guess_chain(const std::string& urdf_path) {
  std::ifstream in{urdf_path};
  if (!in)
    throw kinematics_error("cannot read URDF file '" + urdf_path + "'");
  std::stringstream buf;
  buf << in.rdbuf();
  auto model = urdf::parseURDF(buf.str());
  if (!model)
    throw kinematics_error("URDF '" + urdf_path
                           + "' is malformed: urdfdom could not parse it");
  check_no_self_joint(*model, urdf_path);
  auto root = model->getRoot();
  if (!root)
    throw kinematics_error("URDF '" + urdf_path + "' has no root link");
  // Depth-first: each leaf with the movable joints above it.
  std::vector<std::pair<std::string, int>> leaves;
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> todo{{root, 0}};
  while (!todo.empty()) {
    auto [link, movable] = todo.back();
    todo.pop_back();
    if (link->child_links.empty())
      leaves.emplace_back(link->name, movable);
    for (const auto& c : link->child_links) {
      const auto& j = c->parent_joint;
      const bool moves = j && j->type != urdf::Joint::FIXED;
      todo.emplace_back(c, movable + (moves ? 1 : 0));
    }
  }
  int most = 0;
  for (const auto& [name, n] : leaves)
    most = std::max(most, n);
  if (most == 0)
    throw kinematics_error("URDF '" + urdf_path
                           + "' has no movable joint below its root link '"
                           + root->name + "'");
  std::vector<std::string> best;
  for (const auto& [name, n] : leaves)
    if (n == most)
      best.push_back(name);
  if (best.size() > 1) {
    std::string names;
    for (const auto& b : best)
      names += (names.empty() ? "" : ", ") + b;
    throw kinematics_error("URDF '" + urdf_path + "' has "
                           + std::to_string(best.size()) + " leaf links "
                           + std::to_string(most)
                           + " movable joints below its root: " + names
                           + "; choose the tool point with --tip");
  }
  return {model->getName(), root->name, best.front()};
}

Eigen::VectorXd serial_chain::lower_limits() const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(dof()));
  for (std::size_t i = 0; i < dof(); ++i)
    v[static_cast<Eigen::Index>(i)] = joints_[i].lower;
  return v;
}

Eigen::VectorXd serial_chain::upper_limits() const {
  Eigen::VectorXd v(static_cast<Eigen::Index>(dof()));
  for (std::size_t i = 0; i < dof(); ++i)
    v[static_cast<Eigen::Index>(i)] = joints_[i].upper;
  return v;
}

void serial_chain::check_size(
  const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (static_cast<std::size_t>(q.size()) != dof())
    throw std::invalid_argument("serial_chain: " + std::to_string(q.size())
                                + " joint values for a chain of "
                                + std::to_string(dof()) + " joints");
}

namespace {

Eigen::Isometry3d motion(const chain_joint& j, double q) {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (j.kind == chain_joint::revolute)
    M.linear() = Eigen::AngleAxisd{q, j.axis}.toRotationMatrix();
  else
    M.translation() = j.axis * q;
  return M;
}

} // namespace

Eigen::Isometry3d
serial_chain::forward(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_size(q);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < joints_.size(); ++i)
    X = X * joints_[i].X_prev_joint
        * motion(joints_[i], q[static_cast<Eigen::Index>(i)]);
  return X * X_last_tip_;
}

Eigen::Vector3d
serial_chain::position(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return forward(q).translation();
}

Eigen::Matrix<double, 6, Eigen::Dynamic>
serial_chain::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_size(q);
  const auto n = static_cast<Eigen::Index>(dof());
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
  Eigen::Matrix3Xd axes(3, n), origins(3, n);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& j = joints_[static_cast<std::size_t>(i)];
    X = X * j.X_prev_joint;
    axes.col(i) = X.linear() * j.axis;
    origins.col(i) = X.translation();
    X = X * motion(j, q[i]);
  }
  const Eigen::Vector3d p_tip = (X * X_last_tip_).translation();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& j = joints_[static_cast<std::size_t>(i)];
    if (j.kind == chain_joint::revolute) {
      J.col(i).head<3>() = axes.col(i).cross(p_tip - origins.col(i));
      J.col(i).tail<3>() = axes.col(i);
    } else {
      J.col(i).head<3>() = axes.col(i);
      J.col(i).tail<3>().setZero();
    }
  }
  return J;
}

bool serial_chain::within_limits(
  const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_size(q);
  for (std::size_t i = 0; i < dof(); ++i) {
    auto v = q[static_cast<Eigen::Index>(i)];
    if (v < joints_[i].lower || v > joints_[i].upper)
      return false;
  }
  return true;
}

} // namespace darwin::io
