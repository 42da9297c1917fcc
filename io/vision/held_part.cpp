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

} // namespace

held_part_estimate locate_held_part(const rgbd_frame& f, const object_model& m,
                                    const Eigen::Matrix3d& R,
                                    const Eigen::Vector3d& predicted_tip,
                                    const held_part_options& o) {
  held_part_estimate out;
  const camera& c = f.cam;
  const Eigen::Vector3d half = m.size / 2;
  // The pixel window: the predicted box, grown by the search radius.
  int u0 = c.width, v0 = c.height, u1 = -1, v1 = -1;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner{(k & 1 ? 1 : -1) * (half.x() + o.search_m),
                                 (k & 2 ? 1 : -1) * (half.y() + o.search_m),
                                 k & 4 ? m.size.z() + o.search_m : -o.search_m};
    Eigen::Vector2d uv;
    if (!c.project(predicted_tip + R * corner, uv))
      continue;
    u0 = std::min(u0, static_cast<int>(std::floor(uv.x())));
    v0 = std::min(v0, static_cast<int>(std::floor(uv.y())));
    u1 = std::max(u1, static_cast<int>(std::ceil(uv.x())));
    v1 = std::max(v1, static_cast<int>(std::ceil(uv.y())));
  }
  u0 = std::max(u0, 0);
  v0 = std::max(v0, 0);
  u1 = std::min(u1, c.width - 1);
  v1 = std::min(v1, c.height - 1);
  const Eigen::Vector3d want = chroma_of(m.colour);
  const Eigen::Vector3d centre =
    predicted_tip + R * Eigen::Vector3d{0, 0, half.z()};
  const double reach = half.norm() + o.search_m;
  // The part's pixels as points in its own frame, from the prediction.
  std::vector<Eigen::Vector3d> q;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const uint16_t d = f.depth.at<uint16_t>(v, u);
      if (d == 0)
        continue;
      const auto& px = f.colour.at<cv::Vec3b>(v, u);
      const Eigen::Vector3d rgb{double(px[2]), double(px[1]), double(px[0])};
      const double bright = rgb.sum() / m.colour.sum();
      if (bright < 0.2 || bright > 1.3
          || (chroma_of(rgb) - want).norm() >= o.chroma_tolerance)
        continue;
      const Eigen::Vector3d p =
        c.base_from_camera * (c.ray(u, v) * (d / 1000.0));
      if ((p - centre).norm() > reach)
        continue;
      q.push_back(R.transpose() * (p - predicted_tip));
    }
  out.points = static_cast<int>(q.size());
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
    const double side = to_cam[a] >= 0 ? 1.0 : -1.0;
    // The points within the band of the face's extreme (its 95th
    // percentile, so a stray pixel does not set it).
    std::vector<double> along;
    for (const auto& x : q)
      along.push_back(side * x[a]);
    std::sort(along.begin(), along.end());
    const double top =
      along[static_cast<std::size_t>(0.95 * (along.size() - 1))];
    std::vector<double> face;
    for (double x : along)
      if (x >= top - o.face_band_m)
        face.push_back(x);
    if (std::abs(to_cam[a]) / to_cam.norm() >= 0.15 && face.size() >= 4) {
      t[a] = side * (median_of(face) - half[a]);
      ++out.face_axes;
      continue;
    }
    // A face seen nearly edge-on gives no plane; the faces across show
    // the part's whole length along the axis: its middle.
    const double lo =
      along[static_cast<std::size_t>(0.02 * (along.size() - 1))];
    const double hi =
      along[static_cast<std::size_t>(0.98 * (along.size() - 1))];
    if (hi - lo >= 0.7 * m.size[a]) {
      t[a] = side * 0.5 * (lo + hi);
      ++out.extent_axes;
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
