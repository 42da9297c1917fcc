// OpenCV stays in this one translation unit of the body-schema code.
#include <algorithm>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/robot/body_schema.hpp"

namespace darwin::io {

bool plot_errors(const neural::mlp& net, const body_samples& s,
                 const robot_config& robot, const std::string& path) {
  const int W = 400, H = 400, margin = 50, bar = 30;
  const Eigen::Vector3d lo = robot.trusted_min(), hi = robot.trusted_max();
  cv::Mat1f worst(H, W, 0.0f);
  cv::Mat1b seen(H, W, uchar{0});
  auto e = neural::errors(net, s.q, s.x);
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    double u = (s.x(0, i) - lo[0]) / (hi[0] - lo[0]);
    double v = (s.x(1, i) - lo[1]) / (hi[1] - lo[1]);
    int c = std::clamp(static_cast<int>(u * W), 0, W - 1);
    int r = std::clamp(static_cast<int>((1.0 - v) * H), 0, H - 1);
    float mm = static_cast<float>(e[i] * 1e3);
    worst(r, c) = std::max(worst(r, c), mm);
    seen(r, c) = 255;
  }
  // Spread each sample over a small disc so the map reads as a surface.
  cv::Mat1f spread;
  cv::dilate(worst, spread,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
  cv::Mat1b mask;
  cv::dilate(seen, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
  const float top = 2.0f; // mm at the top of the colour scale
  cv::Mat1b scaled;
  spread.convertTo(scaled, CV_8U, 255.0 / top);
  cv::Mat3b colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(40, 40, 40), ~mask);
  cv::Mat3b canvas(H + 2 * margin, W + 2 * margin + bar + 60,
                   cv::Vec3b(255, 255, 255));
  colour.copyTo(canvas(cv::Rect(margin, margin, W, H)));
  // The task box inside the trusted (sampled) box.
  auto px = [&](double x, double y) {
    return cv::Point(
      margin + static_cast<int>((x - lo[0]) / (hi[0] - lo[0]) * W),
      margin + static_cast<int>((1.0 - (y - lo[1]) / (hi[1] - lo[1])) * H));
  };
  cv::rectangle(canvas, px(robot.workspace_min[0], robot.workspace_min[1]),
                px(robot.workspace_max[0], robot.workspace_max[1]),
                cv::Scalar(255, 255, 255), 1);
  for (int r = 0; r < H; ++r) {
    auto level = static_cast<uchar>(255 - r * 255 / (H - 1));
    cv::Mat1b one(1, 1, level);
    cv::Mat3b c;
    cv::applyColorMap(one, c, cv::COLORMAP_TURBO);
    cv::line(canvas, {margin + W + 20, margin + r},
             {margin + W + 20 + bar, margin + r}, cv::Scalar(c(0, 0)), 1);
  }
  auto text = [&](const std::string& t, cv::Point at, double size = 0.45) {
    cv::putText(canvas, t, at, cv::FONT_HERSHEY_SIMPLEX, size,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  char buf[128];
  std::snprintf(buf, sizeof buf, ">= %.1f mm", top);
  text(buf, {margin + W + 16, margin - 8});
  text("0 mm", {margin + W + 16, margin + H + 18});
  std::snprintf(buf, sizeof buf, "%s body schema: worst error over z, top view",
                robot.name.c_str());
  text(buf, {margin, margin - 20}, 0.5);
  std::snprintf(buf, sizeof buf, "x %.2f..%.2f m", lo[0], hi[0]);
  text(buf, {margin, margin + H + 20});
  std::snprintf(buf, sizeof buf, "y %.2f..%.2f m (white: task workspace)",
                lo[1], hi[1]);
  text(buf, {margin, margin + H + 38});
  return cv::imwrite(path, canvas);
}

} // namespace darwin::io
