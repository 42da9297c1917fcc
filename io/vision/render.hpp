#pragma once
/// @file
/// RGB-D frames of the simulated cell, rendered by ray casting the table
/// and every object's box (with the holes of the fuse boxes as pockets)
/// through a calibrated camera: shaded colour, and depth with the faults
/// of a structured-light sensor (noise growing with z^2, disparity
/// quantisation, dropped pixels at depth edges and out of range). Frames
/// are stored BOP-like: DIR/rgb/NNNNNN.png, DIR/depth/NNNNNN.png (16-bit,
/// mm), DIR/scene_camera.json; recorded sensor frames use the same layout.

#include <random>
#include <string>

#include <opencv2/core.hpp>

#include "io/vision/camera.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

struct rgbd_frame {
  cv::Mat colour; ///< CV_8UC3, BGR
  cv::Mat depth;  ///< CV_16UC1, mm; 0 = no reading
  camera cam;
};

struct render_options {
  bool noise = true;
  unsigned seed = 1;
  /// (the table's place and height are the world's: world::table())
  Eigen::Vector3d table_colour{175, 150, 110};       ///< RGB
  double hole_half_x = 0.0105, hole_half_y = 0.0035; ///< hole mouth, m
  double hole_depth = 0.014;
  double colour_noise = 2.0; ///< grey levels, 1 sigma
};

rgbd_frame render(const world& w, const camera& c,
                  const render_options& o = {});

/// The structured-light sensor over true depths `z` (CV_64F, m along the
/// camera's axis, 0 = nothing): range, noise growing with z^2, disparity
/// quantisation, dropped pixels at depth edges (with opt.noise; else only
/// the range). Every renderer's frames go through it.
cv::Mat sense_depth(const cv::Mat& z, const camera& c,
                    const render_options& opt, std::mt19937& rng);

/// Writes frame `index` into a BOP-like directory (creating it); atomic per
/// file. Throws std::runtime_error naming the path.
void write_frame(const std::string& dir, int index, const rgbd_frame& f);
/// A picture for people (e.g. draw_detections'), DIR/NNNNNN.png, atomic.
void write_picture(const std::string& dir, int index, const cv::Mat& img);
/// Reads frame `index`; throws std::runtime_error naming what is missing
/// or malformed.
rgbd_frame read_frame(const std::string& dir, int index);

/// The depth as a colour map (for people), missing pixels black.
cv::Mat depth_picture(const cv::Mat& depth_mm);

} // namespace darwin::io
