#pragma once
/// @file
/// Camera calibration from checkerboard images (OpenCV): intrinsics from
/// several views, extrinsics (the camera's pose in the robot's base frame)
/// from one view of a board lying at a known pose in that frame. Also
/// renders checkerboards through a known camera, so that calibration can be
/// checked against the truth.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/vision/camera.hpp"

namespace darwin::io {

struct checkerboard {
  int cols = 9, rows = 6; ///< inner corners
  double square_m = 0.025;
};

/// The board as `cam` sees it when the board's frame (origin at its first
/// inner corner, x along cols, y along rows, z into the board) is at
/// `base_from_board`; 8-bit grey, 2x2 supersampled, a white margin of one
/// square, grey background. Gaussian noise of `noise` grey levels.
cv::Mat render_checkerboard(const camera& cam, const checkerboard& b,
                            const Eigen::Isometry3d& base_from_board,
                            double noise = 0, unsigned seed = 1);

struct calibration_result {
  camera cam;         ///< intrinsics filled, pose untouched
  cv::Mat distortion; ///< k1 k2 p1 p2 k3
  double rms_px = 0;  ///< reprojection error
  int views_used = 0;
};

/// Intrinsics from the views in which the whole board is found; throws
/// std::runtime_error when fewer than 3 are usable.
calibration_result calibrate_intrinsics(const std::vector<cv::Mat>& images,
                                        const checkerboard& b);

/// The camera's pose in the base frame from one view of the board at
/// `base_from_board`; throws std::runtime_error when the board is not
/// found.
Eigen::Isometry3d locate_camera(const camera& intrinsics,
                                const cv::Mat& distortion, const cv::Mat& image,
                                const checkerboard& b,
                                const Eigen::Isometry3d& base_from_board);

} // namespace darwin::io
