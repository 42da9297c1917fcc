// OpenCV stays in this one translation unit of the body-schema code.
#include <algorithm>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/robot/body_schema.hpp"
#include "io/robot/reach_evaluation.hpp"

namespace darwin::io {

namespace {

// The box [lo, hi] from above (x-y): each point's value (mm) at its place,
// the worst where several fall together, spread over a small disc so the
// map reads as a surface; colour scale 0..top mm; the task box outlined;
// `rings` (if any) circled in black; `top` mm at the top of the colour
// scale; `background` where no point fell.
bool plot_map(const robot_config& robot, const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi, const std::vector<Eigen::Vector2d>& xy,
              const std::vector<double>& mm, int disc,
              const std::vector<Eigen::Vector2d>& rings, float top,
              cv::Scalar background, const std::string& title,
              const std::string& path) {
  const int W = 400, H = 400, margin = 50, bar = 30;
  cv::Mat1f worst(H, W, 0.0f);
  cv::Mat1b seen(H, W, uchar{0});
  auto cell = [&](const Eigen::Vector2d& p) {
    double u = (p.x() - lo[0]) / (hi[0] - lo[0]);
    double v = (p.y() - lo[1]) / (hi[1] - lo[1]);
    return cv::Point(std::clamp(static_cast<int>(u * W), 0, W - 1),
                     std::clamp(static_cast<int>((1.0 - v) * H), 0, H - 1));
  };
  for (std::size_t i = 0; i < xy.size(); ++i) {
    const auto c = cell(xy[i]);
    worst(c.y, c.x) = std::max(worst(c.y, c.x), static_cast<float>(mm[i]));
    seen(c.y, c.x) = 255;
  }
  cv::Mat1f spread;
  const auto kernel =
    cv::getStructuringElement(cv::MORPH_ELLIPSE, {disc, disc});
  cv::dilate(worst, spread, kernel);
  cv::Mat1b mask;
  cv::dilate(seen, mask, kernel);
  cv::Mat1b scaled;
  spread.convertTo(scaled, CV_8U, 255.0 / top);
  cv::Mat3b colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(background, ~mask);
  cv::Mat3b canvas(H + 2 * margin, W + 2 * margin + bar + 60,
                   cv::Vec3b(255, 255, 255));
  colour.copyTo(canvas(cv::Rect(margin, margin, W, H)));
  auto px = [&](double x, double y) {
    return cv::Point(
      margin + static_cast<int>((x - lo[0]) / (hi[0] - lo[0]) * W),
      margin + static_cast<int>((1.0 - (y - lo[1]) / (hi[1] - lo[1])) * H));
  };
  cv::rectangle(
    canvas, px(robot.workspace_min[0], robot.workspace_min[1]),
    px(robot.workspace_max[0], robot.workspace_max[1]),
    background[0] > 128 ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255), 1);
  for (const auto& r : rings)
    cv::circle(canvas, px(r.x(), r.y()), 6, cv::Scalar(0, 0, 0), 2,
               cv::LINE_AA);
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
  char buf[160];
  std::snprintf(buf, sizeof buf, ">= %.1f mm", top);
  text(buf, {margin + W + 16, margin - 8});
  text("0 mm", {margin + W + 16, margin + H + 18});
  text(title, {margin, margin - 20}, 0.5);
  std::snprintf(buf, sizeof buf, "x %.2f..%.2f m", lo[0], hi[0]);
  text(buf, {margin, margin + H + 20});
  std::snprintf(buf, sizeof buf, "y %.2f..%.2f m (outlined: task workspace)",
                lo[1], hi[1]);
  text(buf, {margin, margin + H + 38});
  return cv::imwrite(path, canvas);
}

} // namespace

bool plot_errors(const neural::mlp& net, const body_samples& s,
                 const robot_config& robot, const std::string& path) {
  auto e = neural::errors(net, s.q, s.x);
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> mm;
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    xy.emplace_back(s.x(0, i), s.x(1, i));
    mm.push_back(e[i] * 1e3);
  }
  return plot_map(robot, robot.trusted_min(), robot.trusted_max(), xy, mm, 9,
                  {}, 2.0f, cv::Scalar(40, 40, 40),
                  robot.name + " body schema: worst error over z, top view",
                  path);
}

bool plot_reach_errors(const robot_config& robot,
                       const std::vector<reach_outcome>& outcomes,
                       const std::string& path) {
  std::vector<Eigen::Vector2d> xy, misses;
  std::vector<double> mm;
  for (const auto& o : outcomes) {
    xy.emplace_back(o.target.x(), o.target.y());
    mm.push_back(o.true_error_m * 1e3);
    if (!(o.true_error_m < 1e-3) || !o.in_limits)
      misses.push_back(xy.back());
  }
  // The task box with a little room around it.
  const Eigen::Vector3d room =
    0.05 * (robot.workspace_max - robot.workspace_min);
  return plot_map(robot, robot.workspace_min - room, robot.workspace_max + room,
                  xy, mm, 7, misses, 1.0f, cv::Scalar(215, 215, 215),
                  robot.name + " PMP reaches: true error (ringed: missed)",
                  path);
}

} // namespace darwin::io
