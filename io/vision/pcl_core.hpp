#pragma once
/// @file
/// The PCL side of the vision pipeline, built into its own shared library
/// (darwin_pcl) for the SSE2 baseline with hidden symbols: Debian's PCL and
/// our AVX build disagree on how Eigen aligns and frees memory (a block
/// one side allocates, the other frees: measured, it crashes), so nothing
/// Eigen crosses this border: plain arrays of floats (x, y, z triples) and
/// doubles only. Only pcl_core.cpp includes PCL (slow to compile).

#define DARWIN_PCL_API __attribute__((visibility("default")))

namespace darwin::io::pcl_core {

/// RANSAC (PCL's SACSegmentation, perpendicular-plane model) of the largest
/// plane within `eps_deg` of perpendicular to `axis` through n points.
/// coef: a, b, c, d of a x + b y + c z + d = 0 with (a, b, c) a unit vector
/// on axis's side; *inliers: the points within threshold_m. False when
/// fewer than min_share of the points lie on it.
DARWIN_PCL_API bool fit_plane(const float* xyz, int n, const double axis[3],
                              double eps_deg, double threshold_m,
                              double min_share, double coef[4], int* inliers);

/// Euclidean clusters (PCL's EuclideanClusterExtraction on a kd-tree):
/// points closer than tolerance_m chain into one cluster; clusters of fewer
/// than min_size points are dropped. labels[i]: the cluster of point i
/// (0 = largest), or -1. Returns the number of clusters.
DARWIN_PCL_API int euclidean_clusters(const float* xyz, int n,
                                      double tolerance_m, int min_size,
                                      int* labels);

} // namespace darwin::io::pcl_core
