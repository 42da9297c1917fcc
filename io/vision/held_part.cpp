#include "io/vision/held_part.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace darwin::io {

namespace {

Eigen::Vector3d chroma_of(const Eigen::Vector3d& rgb) {
  const double s = rgb.sum();
  return s > 1e-9 ? Eigen::Vector3d(rgb / s) : Eigen::Vector3d::Zero();
}

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2),
                   v.end());
  return v[v.size() / 2];
}

// Pins a box along its axis `a` (its size there `size`) from its points
// `q` (its own frame): a side face turned to the camera (`to_cam`) by the
// median of the points on it, else, seen nearly edge-on, the middle of the
// length the faces across show. False when neither holds.
bool pin_axis(const std::vector<Eigen::Vector3d>& q, int a, double size,
              const Eigen::Vector3d& to_cam, const held_part_options& o,
              double& t, bool& by_face) {
  const double side = to_cam[a] >= 0 ? 1.0 : -1.0;
  std::vector<double> along;
  for (const auto& x : q)
    along.push_back(side * x[a]);
  std::sort(along.begin(), along.end());
  // The points within the band of the face's extreme (its 95th
  // percentile, so a stray pixel does not set it).
  const double top = along[static_cast<std::size_t>(0.95 * (along.size() - 1))];
  std::vector<double> face;
  for (double x : along)
    if (x >= top - o.face_band_m)
      face.push_back(x);
  if (std::abs(to_cam[a]) / to_cam.norm() >= 0.15 && face.size() >= 4) {
    t = side * (median_of(face) - size / 2);
    by_face = true;
    return true;
  }
  const double lo = along[static_cast<std::size_t>(0.02 * (along.size() - 1))];
  const double hi = along[static_cast<std::size_t>(0.98 * (along.size() - 1))];
  if (hi - lo < 0.7 * size)
    return false;
  t = side * 0.5 * (lo + hi);
  by_face = false;
  return true;
}

// The pads' middle across (y) from their points `g`: the outer face of
// the pad turned to the camera, its points away from the face's edges
// (with them the face's median came out 0.3-0.6 mm inside: its band took
// in the end face's edge); else, seen edge-on, the length the pads show.
bool pin_grip(const std::vector<Eigen::Vector3d>& g, const grip_view& grip,
              const Eigen::Vector3d& to_cam, const held_part_options& o,
              double& t) {
  const double side = to_cam.y() >= 0 ? 1.0 : -1.0;
  std::vector<double> inner;
  for (const auto& x : g)
    if (std::abs(x.x()) <= grip.along_m / 2 - 0.0025
        && x.z() >= grip.low_m + 0.002 && x.z() <= grip.high_m - 0.002)
      inner.push_back(side * x.y());
  if (std::abs(to_cam.y()) / to_cam.norm() >= 0.08 && inner.size() >= 8) {
    std::sort(inner.begin(), inner.end());
    const double top =
      inner[static_cast<std::size_t>(0.95 * (inner.size() - 1))];
    std::vector<double> face;
    for (double y : inner)
      if (y >= top - o.face_band_m)
        face.push_back(y);
    if (face.size() >= 4) {
      t = side * (median_of(face) - grip.across_m / 2);
      return true;
    }
  }
  bool by_face = false;
  return pin_axis(g, 1, grip.across_m, to_cam, o, t, by_face);
}

} // namespace

held_part_estimate locate_held_part(const rgbd_frame& f, const object_model& m,
                                    const Eigen::Matrix3d& R,
                                    const Eigen::Vector3d& predicted_tip,
                                    const held_part_options& o,
                                    const grip_view& grip) {
  held_part_estimate out;
  const camera& c = f.cam;
  const Eigen::Vector3d half = m.size / 2;
  // The pads' box in the part's frame (empty without pads).
  const bool pads = grip.across_m > 0;
  const Eigen::Vector3d grip_lo{-grip.along_m / 2 - 0.002,
                                -grip.across_m / 2 - 0.004, grip.low_m - 0.002};
  const Eigen::Vector3d grip_hi{grip.along_m / 2 + 0.002,
                                grip.across_m / 2 + 0.004, grip.high_m + 0.002};
  // The pixel window: the predicted box, grown by the search radius, and
  // the pads'.
  int u0 = c.width, v0 = c.height, u1 = -1, v1 = -1;
  auto cover = [&](const Eigen::Vector3d& corner) {
    Eigen::Vector2d uv;
    if (!c.project(predicted_tip + R * corner, uv))
      return;
    u0 = std::min(u0, static_cast<int>(std::floor(uv.x())));
    v0 = std::min(v0, static_cast<int>(std::floor(uv.y())));
    u1 = std::max(u1, static_cast<int>(std::ceil(uv.x())));
    v1 = std::max(v1, static_cast<int>(std::ceil(uv.y())));
  };
  for (int k = 0; k < 8; ++k) {
    cover({(k & 1 ? 1 : -1) * (half.x() + o.search_m),
           (k & 2 ? 1 : -1) * (half.y() + o.search_m),
           k & 4 ? m.size.z() + o.search_m : -o.search_m});
    if (pads)
      cover({k & 1 ? grip_hi.x() : grip_lo.x(),
             k & 2 ? grip_hi.y() : grip_lo.y(),
             k & 4 ? grip_hi.z() : grip_lo.z()});
  }
  u0 = std::max(u0, 0);
  v0 = std::max(v0, 0);
  u1 = std::min(u1, c.width - 1);
  v1 = std::min(v1, c.height - 1);
  const Eigen::Vector3d want = chroma_of(m.colour);
  const Eigen::Vector3d grey = Eigen::Vector3d::Constant(1.0 / 3);
  const Eigen::Vector3d centre =
    predicted_tip + R * Eigen::Vector3d{0, 0, half.z()};
  const double reach = half.norm() + o.search_m;
  // The part's pixels, and the pads', as points in the part's own frame,
  // from the prediction.
  std::vector<Eigen::Vector3d> q, g;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const uint16_t d = f.depth.at<uint16_t>(v, u);
      if (d == 0)
        continue;
      const auto& px = f.colour.at<cv::Vec3b>(v, u);
      const Eigen::Vector3d rgb{double(px[2]), double(px[1]), double(px[0])};
      const Eigen::Vector3d p =
        c.base_from_camera * (c.ray(u, v) * (d / 1000.0));
      const Eigen::Vector3d x = R.transpose() * (p - predicted_tip);
      const double bright = rgb.sum() / m.colour.sum();
      if (bright >= 0.2 && bright <= 1.3
          && (chroma_of(rgb) - want).norm() < o.chroma_tolerance
          && (p - centre).norm() <= reach) {
        q.push_back(x);
        continue;
      }
      if (pads && (chroma_of(rgb) - grey).norm() < o.chroma_tolerance
          && rgb.sum() >= 15 && rgb.sum() <= 3 * 255 * grip.grey * 1.6
          && (x.array() >= grip_lo.array()).all()
          && (x.array() <= grip_hi.array()).all())
        g.push_back(x);
    }
  out.points = static_cast<int>(q.size());
  out.grip_points = static_cast<int>(g.size());
  if (out.points < o.min_points) {
    out.why = "only " + std::to_string(out.points)
              + " pixels of its colour near where the body model puts it";
    return out;
  }
  // Where the camera is, seen from the part: the side faces turned to it.
  const Eigen::Vector3d to_cam =
    R.transpose() * (c.base_from_camera.translation() - predicted_tip);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int a = 0; a < 2; ++a) {
    bool by_face = false;
    if (pin_axis(q, a, m.size[a], to_cam, o, t[a], by_face))
      ++(by_face ? out.face_axes : out.extent_axes);
  }
  // Across the fingers the pads, which centre the part, pin it better
  // than its thin side between them.
  if (pads && out.grip_points >= o.min_grip_points) {
    double across = 0;
    if (pin_grip(g, grip, to_cam, o, across)) {
      t[1] = across;
      out.grip_found = true;
    }
  }
  // The bottom: seen from the side, the lowest points (their 5th
  // percentile band); from above, where the sides hardly show, the top
  // face (the 95th percentile band) less the part's height.
  std::vector<double> z;
  for (const auto& x : q)
    z.push_back(x.z());
  std::sort(z.begin(), z.end());
  const double elevation =
    std::atan2(to_cam.z(), to_cam.head<2>().norm()) * 180 / M_PI;
  std::vector<double> band;
  if (elevation < o.overhead_deg) {
    const double low = z[static_cast<std::size_t>(0.05 * (z.size() - 1))];
    for (double x : z)
      if (x <= low + o.face_band_m)
        band.push_back(x);
    t.z() = median_of(band);
  } else {
    const double high = z[static_cast<std::size_t>(0.95 * (z.size() - 1))];
    for (double x : z)
      if (x >= high - o.face_band_m)
        band.push_back(x);
    t.z() = median_of(band) - m.size.z();
  }
  out.tip = predicted_tip + R * t;
  out.found = true;
  return out;
}

} // namespace darwin::io
