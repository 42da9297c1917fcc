#include "io/vision/calibrate.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace darwin::io {

cv::Mat render_checkerboard(const camera& cam, const checkerboard& b,
                            const Eigen::Isometry3d& base_from_board,
                            double noise, unsigned seed) {
  cv::Mat img(cam.height, cam.width, CV_8U);
  const Eigen::Isometry3d board_from_cam =
    base_from_board.inverse() * cam.base_from_camera;
  const Eigen::Vector3d o = board_from_cam.translation();
  const double s = b.square_m;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      double sum = 0;
      for (int k = 0; k < 4; ++k) {
        const double su = u - 0.25 + 0.5 * (k & 1),
                     sv = v - 0.25 + 0.5 * (k >> 1);
        const Eigen::Vector3d d = board_from_cam.linear() * cam.ray(su, sv);
        double val = 128; // background
        if (std::abs(d.z()) > 1e-12) {
          const double t = -o.z() / d.z();
          if (t > 0) {
            const Eigen::Vector3d p = o + t * d;
            // Squares from -1 to cols (x) and -1 to rows (y); margin beyond.
            const double fx = p.x() / s, fy = p.y() / s;
            if (fx >= -2 && fx <= b.cols + 1 && fy >= -2 && fy <= b.rows + 1) {
              val = 255;
              if (fx >= -1 && fx < b.cols && fy >= -1 && fy < b.rows) {
                const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
                val = ((ix + iy) & 1) ? 255 : 20;
              }
            }
          }
        }
        sum += val;
      }
      img.at<uchar>(v, u) =
        cv::saturate_cast<uchar>(sum / 4 + (noise > 0 ? noise * g(rng) : 0));
    }
  return img;
}

namespace {

std::vector<cv::Point3f> board_points(const checkerboard& b) {
  std::vector<cv::Point3f> pts;
  for (int r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.cols; ++c)
      pts.emplace_back(float(c * b.square_m), float(r * b.square_m), 0.f);
  return pts;
}

bool corners(const cv::Mat& image, const checkerboard& b,
             std::vector<cv::Point2f>& out) {
  cv::Mat grey = image;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  if (!cv::findChessboardCorners(grey, {b.cols, b.rows}, out,
                                 cv::CALIB_CB_ADAPTIVE_THRESH
                                   | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(grey, out, {5, 5}, {-1, -1},
                   {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4});
  return true;
}

} // namespace

calibration_result calibrate_intrinsics(const std::vector<cv::Mat>& images,
                                        const checkerboard& b) {
  if (images.empty())
    throw std::runtime_error("calibration needs images of the checkerboard");
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const auto& im : images) {
    std::vector<cv::Point2f> c;
    if (corners(im, b, c)) {
      image.push_back(c);
      object.push_back(board_points(b));
    }
  }
  if (image.size() < 3)
    throw std::runtime_error(
      "the " + std::to_string(b.cols) + "x" + std::to_string(b.rows)
      + " board was found in " + std::to_string(image.size()) + " of "
      + std::to_string(images.size()) + " images; calibration needs 3");
  calibration_result r;
  cv::Mat K, dist;
  std::vector<cv::Mat> rv, tv;
  r.rms_px =
    cv::calibrateCamera(object, image, images[0].size(), K, dist, rv, tv);
  r.cam.width = images[0].cols;
  r.cam.height = images[0].rows;
  r.cam.fx = K.at<double>(0, 0);
  r.cam.fy = K.at<double>(1, 1);
  r.cam.cx = K.at<double>(0, 2);
  r.cam.cy = K.at<double>(1, 2);
  r.distortion = dist;
  r.views_used = static_cast<int>(image.size());
  return r;
}

Eigen::Isometry3d locate_camera(const camera& in, const cv::Mat& distortion,
                                const cv::Mat& img, const checkerboard& b,
                                const Eigen::Isometry3d& base_from_board) {
  std::vector<cv::Point2f> c;
  if (!corners(img, b, c))
    throw std::runtime_error("the checkerboard is not in the extrinsics image");
  cv::Mat K =
    (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  cv::solvePnP(board_points(b), c, K, distortion, rvec, tvec, false,
               cv::SOLVEPNP_ITERATIVE);
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      cam_from_board.linear()(i, j) = Rm.at<double>(i, j);
    cam_from_board.translation()[i] = tvec.at<double>(i);
  }
  return base_from_board * cam_from_board.inverse();
}

} // namespace darwin::io
