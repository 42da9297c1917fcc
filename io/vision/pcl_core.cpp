// The only translation unit that includes PCL, in its own library: see
// pcl_core.hpp.
#include "io/vision/pcl_core.hpp"

#include <cmath>

#include <pcl/ModelCoefficients.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace darwin::io::pcl_core {

bool fit_plane(const float* xyz, int n, const double axis[3], double eps_deg,
               double threshold_m, double min_share, double coef[4],
               int* inliers) {
  *inliers = 0;
  if (n < 3)
    return false;
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    c->push_back({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]});
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  const Eigen::Vector3f ax{float(axis[0]), float(axis[1]), float(axis[2])};
  seg.setAxis(ax);
  seg.setEpsAngle(eps_deg * M_PI / 180);
  seg.setDistanceThreshold(threshold_m);
  seg.setMaxIterations(200);
  seg.setInputCloud(c);
  pcl::PointIndices in;
  pcl::ModelCoefficients m;
  seg.segment(in, m);
  if (m.values.size() != 4 || double(in.indices.size()) < min_share * double(n))
    return false;
  double a = m.values[0], b = m.values[1], cc = m.values[2], d = m.values[3];
  const double norm = std::sqrt(a * a + b * b + cc * cc);
  if (norm < 1e-9)
    return false;
  const double side = a * axis[0] + b * axis[1] + cc * axis[2] < 0 ? -1 : 1;
  coef[0] = side * a / norm;
  coef[1] = side * b / norm;
  coef[2] = side * cc / norm;
  coef[3] = side * d / norm;
  *inliers = static_cast<int>(in.indices.size());
  return true;
}

int euclidean_clusters(const float* xyz, int n, double tolerance_m,
                       int min_size, int* labels) {
  for (int i = 0; i < n; ++i)
    labels[i] = -1;
  if (n <= 0)
    return 0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    c->push_back({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]});
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
    new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(c);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance_m);
  ec.setMinClusterSize(std::max(1, min_size));
  ec.setMaxClusterSize(n);
  ec.setSearchMethod(tree);
  ec.setInputCloud(c);
  std::vector<pcl::PointIndices> found; // PCL sorts them, largest first
  ec.extract(found);
  for (std::size_t k = 0; k < found.size(); ++k)
    for (int i : found[k].indices)
      labels[i] = static_cast<int>(k);
  return static_cast<int>(found.size());
}

} // namespace darwin::io::pcl_core
