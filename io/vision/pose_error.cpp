#include "io/vision/pose_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace darwin::io {

pose_error score_pose(const object_model& m, const Eigen::Isometry3d& est,
                      const Eigen::Isometry3d& truth) {
  pose_error e;
  e.translation_m = (est.translation() - truth.translation()).norm();
  auto angle = [](const Eigen::Matrix3d& R) {
    return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
  };
  const Eigen::Matrix3d dR = est.linear().transpose() * truth.linear();
  e.rotation_deg = angle(dR);
  if (m.symmetric)
    e.rotation_deg = std::min(
      e.rotation_deg,
      angle(dR * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).matrix()));
  // Model points: the 8 corners and 6 face centres of its box.
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d h{m.size.x() / 2, m.size.y() / 2, m.size.z()};
  for (int k = 0; k < 8; ++k)
    pts.push_back({(k & 1 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(),
                   (k & 4) ? h.z() : 0.0});
  for (int a = 0; a < 3; ++a)
    for (int s : {-1, 1}) {
      Eigen::Vector3d c{0, 0, h.z() / 2};
      c[a] = a == 2 ? (s > 0 ? h.z() : 0.0) : s * h[a];
      pts.push_back(c);
    }
  e.diameter_m = m.size.norm();
  double sum = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d a = est * p;
    if (!m.symmetric) {
      sum += (a - truth * p).norm();
      continue;
    }
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : pts)
      best = std::min(best, (a - truth * q).norm());
    sum += best;
  }
  e.add_m = sum / static_cast<double>(pts.size());
  return e;
}

std::vector<object_score> score_detections(const cell& w,
                                           const std::vector<detection>& ds) {
  std::vector<object_score> out;
  for (const auto& obj : w.objects()) {
    object_score s{obj.id, obj.kind, false, {}};
    for (const auto& d : ds)
      if (d.kind == obj.kind && d.has_pose) {
        s.found = true;
        s.error = score_pose(w.model(obj.kind), d.pose, obj.pose);
        break;
      }
    out.push_back(s);
  }
  return out;
}

} // namespace darwin::io
