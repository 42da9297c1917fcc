#include "io/vision/detect.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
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

// The top face's outline, measured without the depth's noise: its pixels
// (the top-band points as bright as most of them: a side face is lit
// differently, and a band of depth cannot tell its upper millimetres from
// the top), the hole mouths inside filled in, each pixel's ray cut with the
// plane of the top (the model's height above the table: the depth's own
// height is biased by its quantisation), weighted by the area it covers
// there. The centroid and principal axis of that region are the face's
// centre and yaw: unbiased in an oblique view, where the extremes of noisy
// points are not (they reach further on the side more points are seen
// from). True when it did; keeps `pose` (false) when the region is not the
// whole face (occluded or cut by the image's border); a square's axis
// stays the coarse fit's.
bool refine_by_top_face(const rgbd_frame& f, const object_model& m,
                        const detect_options& o,
                        const std::vector<Eigen::Vector3d>& pts,
                        const std::vector<cv::Point>& px, double top,
                        Eigen::Isometry3d& pose) {
  std::vector<std::size_t> band;
  std::vector<double> bright;
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (std::abs(pts[k].z() - top) < o.top_band_m) {
      band.push_back(k);
      const auto& c = f.colour.at<cv::Vec3b>(px[k]);
      bright.push_back(double(c[0]) + c[1] + c[2]);
    }
  if (band.size() < 50)
    return false;
  std::vector<double> sorted = bright;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2),
                   sorted.end());
  const double typical = sorted[sorted.size() / 2];
  cv::Rect box = cv::boundingRect(px);
  box.x -= 1, box.y -= 1, box.width += 2, box.height += 2;
  if (box.x < 1 || box.y < 1 || box.x + box.width >= f.colour.cols - 1
      || box.y + box.height >= f.colour.rows - 1)
    return false; // at the image's border: the face may be cut
  cv::Mat face(box.size(), CV_8U, cv::Scalar(0));
  auto face_lit = [&](const cv::Vec3b& c) {
    return std::abs(double(c[0]) + c[1] + c[2] - typical)
           < o.face_brightness * typical;
  };
  for (std::size_t i = 0; i < band.size(); ++i)
    if (std::abs(bright[i] - typical) < o.face_brightness * typical)
      face.at<uchar>(px[band[i]] - box.tl()) = 255;
  // Pixels the depth sensor dropped (it drops half of those at a depth
  // edge: the face's far rim, never the rim it shares with a side face)
  // are the face's when their colour is: else the outline is eaten on
  // one side only.
  const Eigen::Vector3d want = chroma(m.colour);
  for (int y = 0; y < face.rows; ++y)
    for (int x = 0; x < face.cols; ++x) {
      const cv::Point p{x + box.x, y + box.y};
      if (face.at<uchar>(y, x) || f.depth.at<uint16_t>(p) != 0)
        continue;
      const auto& c = f.colour.at<cv::Vec3b>(p);
      const Eigen::Vector3d rgb{double(c[2]), double(c[1]), double(c[0])};
      if (face_lit(c) && (chroma(rgb) - want).norm() < o.chroma_tolerance)
        face.at<uchar>(y, x) = 255;
    }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(face.clone(), contours, cv::RETR_EXTERNAL,
                   cv::CHAIN_APPROX_NONE);
  if (contours.empty())
    return false;
  std::size_t outline = 0;
  for (std::size_t c = 1; c < contours.size(); ++c)
    if (cv::contourArea(contours[c]) > cv::contourArea(contours[outline]))
      outline = c;
  face.setTo(0);
  cv::drawContours(face, contours, int(outline), cv::Scalar(255), cv::FILLED);
  const double z = o.table_z + m.size.z();
  const Eigen::Vector3d C = f.cam.base_from_camera.translation();
  const Eigen::Matrix3d R = f.cam.base_from_camera.linear();
  auto on_top = [&](double u, double v, Eigen::Vector2d& q) {
    const Eigen::Vector3d d = R * f.cam.ray(u, v);
    if (d.z() > -1e-9)
      return false;
    q = (C + (z - C.z()) / d.z() * d).head<2>();
    return true;
  };
  double W = 0;
  Eigen::Vector2d S = Eigen::Vector2d::Zero();
  Eigen::Matrix2d SS = Eigen::Matrix2d::Zero();
  for (int y = 0; y < face.rows; ++y)
    for (int x = 0; x < face.cols; ++x) {
      if (!face.at<uchar>(y, x))
        continue;
      const double u = x + box.x, v = y + box.y;
      Eigen::Vector2d q, du0, du1, dv0, dv1;
      if (!on_top(u, v, q) || !on_top(u - 0.5, v, du0)
          || !on_top(u + 0.5, v, du1) || !on_top(u, v - 0.5, dv0)
          || !on_top(u, v + 0.5, dv1))
        return false;
      const Eigen::Vector2d a = du1 - du0, b = dv1 - dv0;
      const double w = std::abs(a.x() * b.y() - a.y() * b.x());
      W += w;
      S += w * q;
      SS += w * q * q.transpose();
    }
  if (W <= 0)
    return false;
  const Eigen::Vector2d c = S / W;
  const Eigen::Matrix2d cov = SS / W - c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  if (es.info() != Eigen::Success)
    return false;
  // A rectangle's variance along a side of length L is L^2 / 12.
  const double L1 = std::sqrt(12 * std::max(0.0, es.eigenvalues()[1]));
  const double L2 = std::sqrt(12 * std::max(0.0, es.eigenvalues()[0]));
  const double X = std::max(m.size.x(), m.size.y());
  const double Y = std::min(m.size.x(), m.size.y());
  if (std::abs(L1 - X) > o.face_size_tolerance * X
      || std::abs(L2 - Y) > o.face_size_tolerance * Y
      || std::abs(W - X * Y) > o.face_size_tolerance * X * Y)
    return false; // not the whole face
  pose.translation().head<2>() = c;
  if (X - Y < 0.05 * X)
    return true; // a square: the axis is the coarse fit's
  const Eigen::Vector2d e = es.eigenvectors().col(1);
  double yaw = std::atan2(e.y(), e.x());
  if (m.size.y() > m.size.x())
    yaw += M_PI / 2;
  // The side the coarse fit (and its hole pattern) chose.
  const double coarse = std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
  for (double turn : {M_PI, -M_PI})
    if (std::abs(std::remainder(yaw + turn - coarse, 2 * M_PI))
        < std::abs(std::remainder(yaw - coarse, 2 * M_PI)))
      yaw += turn;
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
  return true;
}

// The pose of one object of model m from its points (base frame): the top
// face's footprint, resting on the table or, for a kind without holes held
// clearly above its height, placed by that face; the hole pattern picks
// the 180 degree hypothesis. Leaves d without a pose when the points are
// not this kind's.
void place(const rgbd_frame& f, const object_model& m, const detect_options& o,
           const std::vector<Eigen::Vector3d>& pts,
           const std::vector<cv::Point>& px, detection& d) {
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
  if (o.refine_top_face && !elevated)
    d.whole = refine_by_top_face(f, m, o, pts, px, top, pose);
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
        std::vector<cv::Point> px;
        cv::Rect box;
        for (std::size_t k = 0; k < all.size(); ++k)
          if (cluster[k] == c) {
            pts.push_back(all[k]);
            px.push_back(where[k]);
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
        place(f, m, o, pts, px, d);
        out.push_back(d);
      }
    }
  }
  // A speck without a pose inside an object of a near colour (within twice
  // the tolerance) is that object's shaded or mixed pixels, not another
  // object: the fuse box's and the composite's blues are 0.10 apart, and
  // 20 pixels by the fuse box's slot read as a comf (#37, the assembly
  // scene as written). Kinds far apart in colour (a fuse in a stand) stay.
  std::vector<detection> kept;
  for (const auto& d : out) {
    bool part_of_another = false;
    const cv::Point centre{d.box.x + d.box.width / 2,
                           d.box.y + d.box.height / 2};
    if (!d.has_pose)
      for (const auto& e : out)
        part_of_another = part_of_another
                          || (e.has_pose && e.box.contains(centre)
                              && (chroma(models.at(e.kind).colour)
                                  - chroma(models.at(d.kind).colour))
                                     .norm()
                                   < 2 * o.chroma_tolerance);
    if (!part_of_another)
      kept.push_back(d);
  }
  return kept;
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
