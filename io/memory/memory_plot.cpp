#include "io/memory/memory_plot.hpp"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "neural/memory/sheet.hpp"

namespace darwin::io {

namespace mm = neural::memory;

namespace {

constexpr int cell = 16, label_w = 120, title_h = 28;

bool has(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// The meaning of row r of a sheet, from its tags alone.
std::string row_label(const std::vector<int>& active, int r) {
  std::vector<int> in_row;
  for (int n : active)
    if (n / mm::cols == r)
      in_row.push_back(n);
  if (in_row.empty())
    return std::to_string(r);
  try {
    auto rows = mm::decode(in_row);
    if (rows.size() == 1)
      return std::to_string(r) + " " + mm::to_string(rows[0].kind);
  } catch (const mm::sheet_error&) {
  }
  return std::to_string(r) + " ?";
}

// Tag column colours (BGR): 43 action, 44/45 reward, 46 body, 47 object,
// 48 goal, 49 root.
cv::Scalar tag_colour(int c) {
  switch (c) {
  case 43:
    return {200, 120, 30};
  case 44:
  case 45:
    return {40, 160, 40};
  case 46:
    return {30, 120, 220};
  case 47:
    return {160, 60, 160};
  case 48:
  case 49:
    return {40, 40, 200};
  default:
    return {90, 90, 90};
  }
}

// marks: 0 none, 1 active, 2 false (orange), 3 missing (red).
void draw_sheet(cv::Mat& img, int x0, int y0, const std::vector<int>& active,
                const std::vector<int>& stored, bool diff,
                const std::string& caption) {
  cv::putText(img, caption, {x0 + label_w, y0 - 8}, cv::FONT_HERSHEY_SIMPLEX,
              0.5, {0, 0, 0}, 1, cv::LINE_AA);
  const auto& labels = stored.empty() ? active : stored;
  for (int r = 0; r < mm::rows; ++r) {
    cv::putText(img, row_label(labels, r), {x0 + 4, y0 + r * cell + 12},
                cv::FONT_HERSHEY_SIMPLEX, 0.38, {0, 0, 0}, 1, cv::LINE_AA);
    for (int c = 0; c < mm::cols; ++c) {
      const int n = r * mm::cols + c;
      cv::Rect box(x0 + label_w + c * cell, y0 + r * cell, cell, cell);
      const bool tag = c >= mm::payload_cols;
      cv::Scalar bg =
        tag ? cv::Scalar(235, 235, 250) : cv::Scalar(255, 255, 255);
      cv::rectangle(img, box, bg, cv::FILLED);
      const bool on = has(active, n), want = has(stored, n);
      if (on)
        cv::rectangle(img, box, tag ? tag_colour(c) : cv::Scalar(20, 20, 20),
                      cv::FILLED);
      if (diff && on && !want)
        cv::rectangle(img, box, {0, 140, 255}, cv::FILLED);
      if (diff && !on && want)
        cv::rectangle(img, box, {0, 0, 230}, 2);
      cv::rectangle(img, box, {200, 200, 200}, 1);
    }
  }
}

void write(const cv::Mat& img, const std::string& png) {
  bool ok = false;
  try {
    ok = cv::imwrite(png, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write '" + png + "': " + e.what());
  }
  if (!ok)
    throw std::runtime_error("cannot write '" + png + "'");
}

} // namespace

void plot_episode(const std::vector<int>& active, const std::string& title,
                  const std::string& png) {
  cv::Mat img(title_h + 20 + mm::rows * cell + 10,
              label_w + mm::cols * cell + 20, CV_8UC3, cv::Scalar::all(255));
  cv::putText(img, title, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1,
              cv::LINE_AA);
  draw_sheet(img, 4, title_h + 20, active, {}, false, "");
  write(img, png);
}

void plot_recall(const std::vector<int>& cue, const std::vector<int>& recalled,
                 const std::vector<int>& stored, const std::string& title,
                 const std::string& png) {
  const int w = label_w + mm::cols * cell + 20;
  cv::Mat img(title_h + 20 + mm::rows * cell + 10, 3 * w, CV_8UC3,
              cv::Scalar::all(255));
  cv::putText(img, title, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1,
              cv::LINE_AA);
  draw_sheet(img, 4, title_h + 20, cue, stored, false, "cue");
  draw_sheet(img, 4 + w, title_h + 20, recalled, stored, true,
             "recalled (orange: false, red box: missing)");
  draw_sheet(img, 4 + 2 * w, title_h + 20, stored, stored, false, "stored");
  write(img, png);
}

void plot_connectivity(const Eigen::MatrixXf& T, const std::string& title,
                       const std::string& png) {
  const int n = static_cast<int>(T.rows());
  cv::Mat img(n + title_h, n, CV_8UC3, cv::Scalar::all(255));
  cv::putText(img, title, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1,
              cv::LINE_AA);
  for (int k = mm::cols; k < n; k += mm::cols) {
    cv::line(img, {0, title_h + k}, {n - 1, title_h + k}, {220, 200, 160}, 1);
    cv::line(img, {k, title_h}, {k, title_h + n - 1}, {220, 200, 160}, 1);
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (T(i, j) != 0.0f)
        img.at<cv::Vec3b>(title_h + i, j) = {40, 40, 40};
  write(img, png);
}

} // namespace darwin::io
