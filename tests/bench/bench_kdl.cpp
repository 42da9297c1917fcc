/// @file
/// KDL's ChainIkSolverPos_LMA on the targets bench_pmp writes: a separate
/// process because Debian's KDL is built without AVX (see CMakeLists.txt).
/// Reads the URDF with urdfdom and builds the KDL chain itself.
///
///   bench_kdl URDF BASE TIP TARGETS RESULTS q0_rad...
/// TARGETS: "x y z" per line (m). RESULTS: "seconds q..." per line (rad).

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <urdf_parser/urdf_parser.h>

int main(int argc, char** argv) {
  if (argc < 7) {
    std::cerr << "usage: bench_kdl URDF BASE TIP TARGETS RESULTS q0...\n";
    return 2;
  }
  std::ifstream f{argv[1]};
  std::stringstream xml;
  xml << f.rdbuf();
  auto model = urdf::parseURDF(xml.str());
  if (!model) {
    std::cerr << "bench_kdl: cannot parse " << argv[1] << "\n";
    return 2;
  }
  std::vector<urdf::JointConstSharedPtr> path;
  for (auto link = model->getLink(argv[3]); link && link->name != argv[2];
       link = link->getParent())
    path.push_back(link->parent_joint);
  KDL::Chain chain;
  for (auto i = path.rbegin(); i != path.rend(); ++i) {
    const auto& j = **i;
    const auto& o = j.parent_to_joint_origin_transform;
    KDL::Frame origin{KDL::Rotation::Quaternion(o.rotation.x, o.rotation.y,
                                                o.rotation.z, o.rotation.w),
                      KDL::Vector{o.position.x, o.position.y, o.position.z}};
    if (j.type == urdf::Joint::FIXED) {
      chain.addSegment(KDL::Segment{KDL::Joint{KDL::Joint::None}, origin});
      continue;
    }
    KDL::Vector axis{j.axis.x, j.axis.y, j.axis.z};
    auto type = j.type == urdf::Joint::PRISMATIC ? KDL::Joint::TransAxis
                                                 : KDL::Joint::RotAxis;
    chain.addSegment(KDL::Segment{KDL::Joint{KDL::Joint::None}, origin});
    chain.addSegment(KDL::Segment{KDL::Joint{KDL::Vector::Zero(), axis, type},
                                  KDL::Frame::Identity()});
  }
  const unsigned n = chain.getNrOfJoints();
  if (static_cast<unsigned>(argc - 6) != n) {
    std::cerr << "bench_kdl: " << n << " joints but " << argc - 6
              << " start values\n";
    return 2;
  }
  KDL::JntArray init(n), out(n);
  for (unsigned k = 0; k < n; ++k)
    init(k) = std::atof(argv[6 + k]);
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 1, 1, 0, 0, 0; // position only
  KDL::ChainIkSolverPos_LMA solver{chain, L};
  std::ifstream targets{argv[4]};
  std::ofstream results{argv[5]};
  results.precision(17);
  for (double x, y, z; targets >> x >> y >> z;) {
    auto t0 = std::chrono::steady_clock::now();
    solver.CartToJnt(init, KDL::Frame{KDL::Vector{x, y, z}}, out);
    double sec =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
    results << sec;
    for (unsigned k = 0; k < n; ++k)
      results << " " << out(k);
    results << "\n";
  }
  return 0;
}
