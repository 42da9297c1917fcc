#include "io/vision/detect.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "io/vision/pcl_core.hpp"

namespace darwin::io {

namespace {

Eigen::Vector3d chroma(const Eigen::Vector3d& rgb) {
  const double s = rgb.sum();
  return s > 1e-9 ? Eigen::Vector3d(rgb / s) : Eigen::Vector3d::Zero();
}

// Base-frame point of pixel (u, v) at depth z (m).
Eigen::Vector3d back_project(const camera& c, double u, double v, double z) {
  return c.base_from_camera * (c.ray(u, v) * z);
}

void check_frame(const rgbd_frame& f) {
  if (f.colour.empty() || f.depth.empty())
    throw std::invalid_argument("an RGB-D frame needs colour and depth");
  if (f.colour.size() != f.depth.size() || f.colour.type() != CV_8UC3
      || f.depth.type() != CV_16UC1)
    throw std::invalid_argument("colour (8-bit BGR) and depth (16-bit mm) "
                                "must have the same size");
}

// Euclidean clusters (PCL) of an object's points, labels per point, 0 the
// largest; points spanning no more than `height` are one object (the usual
// case, and the costly one to cluster: a stand is 10 000 points), so only
// a taller spread is clustered.
int depth_clusters(const std::vector<Eigen::Vector3d>& pts, double height,
                   double tolerance, std::vector<int>& labels) {
  labels.assign(pts.size(), 0);
  double lo = pts[0].z(), hi = pts[0].z();
  for (const auto& p : pts) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  if (hi - lo <= height + tolerance)
    return 1;
  std::vector<float> xyz;
  xyz.reserve(3 * pts.size());
  for (const auto& p : pts)
    xyz.insert(xyz.end(), {float(p.x()), float(p.y()), float(p.z())});
  return pcl_core::euclidean_clusters(xyz.data(), static_cast<int>(pts.size()),
                                      tolerance, 10, labels.data());
}

// The pose of one object of model m from its points (base frame): the top
// face's footprint, resting on the table or, for a kind without holes held
// clearly above its height, placed by that face; the hole pattern picks
// the 180 degree hypothesis. Leaves d without a pose when the points are
// not this kind's.
void place(const rgbd_frame& f, const object_model& m, const detect_options& o,
           const std::vector<Eigen::Vector3d>& pts, detection& d) {
  const int W = f.colour.cols, H = f.colour.rows;
  // The top face: the points near the highest ones (robust: the 90th
  // percentile of z).
  std::vector<double> zs;
  for (const auto& p : pts)
    zs.push_back(p.z());
  std::nth_element(zs.begin(), zs.begin() + long(zs.size() * 9 / 10), zs.end());
  const double top = zs[zs.size() * 9 / 10];
  std::vector<cv::Point2f> xy;
  for (const auto& p : pts)
    if (std::abs(p.z() - top) < o.top_band_m)
      xy.emplace_back(float(p.x()), float(p.y()));
  // Its height above the table: this kind's, or clearly more for a
  // kind without holes (held in the gripper, or standing in a hole):
  // then the top face sets where it is.
  const double lift = top - o.table_z - m.size.z();
  const bool elevated = lift > 0.008 && m.holes.empty();
  if (xy.size() < 5 || (std::abs(lift) > 0.008 && !elevated))
    return; // not this kind's height: no pose
  const cv::RotatedRect rr = cv::minAreaRect(xy);
  // minAreaRect's angle is of its "width" side; align it with the
  // model's longer side (x).
  double yaw = rr.angle * M_PI / 180.0;
  double wide = rr.size.width, narrow = rr.size.height;
  if (wide < narrow) {
    std::swap(wide, narrow);
    yaw += M_PI / 2;
  }
  d.footprint_m = {wide, narrow};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d{rr.center.x, rr.center.y,
                                       elevated ? top - m.size.z() : o.table_z};
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
  // The hole pattern breaks the 180 degree symmetry: count the pocket
  // readings at each hypothesis' hole mouths.
  if (!m.holes.empty()) {
    int best = -1;
    Eigen::Isometry3d chosen = pose;
    for (int flip = 0; flip < 2; ++flip) {
      Eigen::Isometry3d p = pose;
      if (flip)
        p.linear() =
          p.linear()
          * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).matrix();
      int deep = 0;
      for (const auto& h : m.holes) {
        Eigen::Vector2d uv;
        if (!f.cam.project(p * h, uv))
          continue;
        const int u = int(std::lround(uv.x())), v = int(std::lround(uv.y()));
        if (u < 0 || v < 0 || u >= W || v >= H)
          continue;
        const uint16_t z = f.depth.at<uint16_t>(v, u);
        if (z == 0)
          continue;
        const Eigen::Vector3d q = back_project(f.cam, u, v, z / 1000.0);
        deep += q.z() < top - 0.006;
      }
      if (deep > best) {
        best = deep;
        chosen = p;
      }
    }
    pose = chosen;
  } else {
    // Symmetric under 180 degrees: report yaw in (-90, 90].
    double y = std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
    if (y > M_PI / 2)
      y -= M_PI;
    if (y <= -M_PI / 2)
      y += M_PI;
    pose.linear() = Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()).matrix();
  }
  d.pose = pose;
  d.has_pose = true;
  const double fit = std::min(wide / m.size.x(), m.size.x() / wide)
                     * std::min(narrow / m.size.y(), m.size.y() / narrow);
  d.confidence = std::clamp(fit, 0.0, 1.0);
}

} // namespace

table_estimate estimate_table(const rgbd_frame& f, const detect_options& o) {
  check_frame(f);
  table_estimate t;
  std::vector<float> xyz;
  const int k = std::max(1, o.table_stride);
  for (int v = 0; v < f.depth.rows; v += k)
    for (int u = 0; u < f.depth.cols; u += k)
      if (const uint16_t z = f.depth.at<uint16_t>(v, u); z != 0) {
        const Eigen::Vector3d p = back_project(f.cam, u, v, z / 1000.0);
        xyz.insert(xyz.end(), {float(p.x()), float(p.y()), float(p.z())});
      }
  t.points = static_cast<int>(xyz.size() / 3);
  const double up[3] = {0, 0, 1};
  double coef[4];
  t.found = pcl_core::fit_plane(xyz.data(), t.points, up, 15.0,
                                o.table_threshold_m, 0.3, coef, &t.inliers);
  if (!t.found)
    return t;
  const Eigen::Vector3d n{coef[0], coef[1], coef[2]};
  const Eigen::Vector3d C = f.cam.base_from_camera.translation();
  // Rotate about the camera's centre so the plane is level (an error of
  // the camera's orientation turns the world about that centre), then
  // shift it to table_z.
  const Eigen::Matrix3d R =
    Eigen::Quaterniond::FromTwoVectors(n, Eigen::Vector3d::UnitZ())
      .toRotationMatrix();
  t.tilt_deg = std::acos(std::clamp(n.z(), -1.0, 1.0)) * 180 / M_PI;
  const double dist = n.dot(C) + coef[3]; // camera above the plane
  t.height_m = dist;
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = R;
  turn.translation() = C - R * C;
  // After the turn the plane is z = C.z - dist.
  const double shift = o.table_z - (C.z() - dist);
  t.correction = Eigen::Translation3d(0, 0, shift) * turn;
  t.applied =
    t.tilt_deg <= o.max_tilt_deg && std::abs(shift) <= o.max_shift_m
    && (t.tilt_deg > o.min_tilt_deg || std::abs(shift) > o.min_shift_m);
  return t;
}

std::vector<detection> detect(const rgbd_frame& frame,
                              const std::map<std::string, object_model>& models,
                              const detect_options& o, table_estimate* table) {
  check_frame(frame);
  rgbd_frame corrected;
  const rgbd_frame* use = &frame;
  if (o.fit_table) {
    const auto t = estimate_table(frame, o);
    if (table)
      *table = t;
    if (t.applied) {
      corrected.colour = frame.colour;
      corrected.depth = frame.depth;
      corrected.cam = frame.cam;
      corrected.cam.base_from_camera =
        t.correction * frame.cam.base_from_camera;
      use = &corrected;
    }
  }
  const rgbd_frame& f = *use;
  const int W = f.colour.cols, H = f.colour.rows;
  // Per pixel: its chromaticity and brightness.
  std::vector<detection> out;
  for (const auto& [kind, m] : models) {
    const Eigen::Vector3d want = chroma(m.colour);
    // Kinds of the same chromaticity (a fuse box and the composite one)
    // are told apart by height below.
    cv::Mat mask(H, W, CV_8U, cv::Scalar(0));
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const auto& px = f.colour.at<cv::Vec3b>(v, u);
        const Eigen::Vector3d rgb{double(px[2]), double(px[1]), double(px[0])};
        const double bright = rgb.sum() / m.colour.sum();
        if (bright < 0.2 || bright > 1.3)
          continue;
        if ((chroma(rgb) - want).norm() < o.chroma_tolerance)
          mask.at<uchar>(v, u) = 255;
      }
    // Dark pockets of the holes belong to the object: close them.
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats,
                                                   centroids, 8, CV_32S);
    for (int l = 1; l < n; ++l) {
      const int area = stats.at<int>(l, cv::CC_STAT_AREA);
      if (area < o.min_pixels)
        continue;
      detection d;
      d.kind = kind;
      d.pixels = area;
      d.box = {stats.at<int>(l, cv::CC_STAT_LEFT),
               stats.at<int>(l, cv::CC_STAT_TOP),
               stats.at<int>(l, cv::CC_STAT_WIDTH),
               stats.at<int>(l, cv::CC_STAT_HEIGHT)};
      // 3D: the component's points with depth, in the base frame, less
      // the table's (shadows and mixed pixels at the object's foot).
      std::vector<Eigen::Vector3d> all;
      std::vector<cv::Point> where;
      for (int v = d.box.y; v < d.box.y + d.box.height; ++v)
        for (int u = d.box.x; u < d.box.x + d.box.width; ++u) {
          if (labels.at<int>(v, u) != l)
            continue;
          const uint16_t z = f.depth.at<uint16_t>(v, u);
          if (z == 0)
            continue;
          const Eigen::Vector3d p = back_project(f.cam, u, v, z / 1000.0);
          if (p.z() < o.table_z + o.table_threshold_m)
            continue;
          all.push_back(p);
          where.emplace_back(u, v);
        }
      if (all.size() < 10) {
        out.push_back(d);
        continue;
      }
      // One colour component can hold objects apart in depth (a fuse in
      // the gripper over one on the table); small clusters beside a large
      // one (hole pockets, flying pixels) are not objects.
      std::vector<int> cluster;
      const int clusters =
        depth_clusters(all, m.size.z(), o.cluster_tolerance_m, cluster);
      if (clusters == 0) {
        out.push_back(d); // only specks: seen, no pose
        continue;
      }
      std::size_t largest = 0;
      for (int c : cluster)
        largest += c == 0;
      const detection component = d;
      for (int c = 0; c < clusters; ++c) {
        std::vector<Eigen::Vector3d> pts;
        cv::Rect box;
        for (std::size_t k = 0; k < all.size(); ++k)
          if (cluster[k] == c) {
            pts.push_back(all[k]);
            box = pts.size() == 1 ? cv::Rect(where[k], cv::Size(1, 1))
                                  : (box | cv::Rect(where[k], cv::Size(1, 1)));
          }
        if (c > 0 && pts.size() * 10 < largest)
          continue;
        d = component;
        if (clusters > 1) {
          d.box = box;
          d.pixels = static_cast<int>(pts.size());
        }
        place(f, m, o, pts, d);
        out.push_back(d);
      }
    }
  }
  return out;
}

cv::Mat draw_detections(const rgbd_frame& f, const std::vector<detection>& ds) {
  cv::Mat img = f.colour.clone();
  for (const auto& d : ds) {
    cv::rectangle(img, d.box, {0, 255, 255}, 1);
    cv::putText(img, d.kind, {d.box.x, std::max(10, d.box.y - 3)},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 255, 255}, 1, cv::LINE_AA);
    if (!d.has_pose)
      continue;
    Eigen::Vector2d o, a;
    if (!f.cam.project(d.pose.translation(), o))
      continue;
    const cv::Scalar colours[3] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
    for (int k = 0; k < 3; ++k)
      if (f.cam.project(d.pose * (0.03 * Eigen::Vector3d::Unit(k)), a))
        cv::line(img, {int(o.x()), int(o.y())}, {int(a.x()), int(a.y())},
                 colours[k], 2, cv::LINE_AA);
  }
  return img;
}

} // namespace darwin::io
