#pragma once

// The column blocks computeFeatures (Features.cpp) assembles, one source per concern:
// colour (ColourFeatures.cpp), geometry (GeometryFeatures.cpp) and context
// (ContextFeatures.cpp). Each writes its columns into the matrix from `col` and advances it.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/base/Progress.h"
#include "peduncle/core/cloud/LabeledCloud.h"
#include "peduncle/core/features/Features.h"

namespace peduncle::core::detail {

constexpr double kPi = 3.14159265358979323846;
/// Columns of the context block.
constexpr int kContextColumns = 5;

/// rgbToHsv of every point; the colour and the context columns both read it.
std::vector<Eigen::Vector3f> pointHsv(const LabeledCloud& cloud);
/// hsv: H, S, V; hue2: cos H, sin H, S, V; none: nothing.
void writeColourColumns(ColourFeature colour, const std::vector<Eigen::Vector3f>& hsv,
                        FeatureMatrix& fm, int& col);

/// The positions as a PCL cloud, with the sensor origin.
pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const LabeledCloud& cloud);

/// The cloud as PCL's feature estimators see it: points, a k-d tree over them and normals
/// oriented towards the sensor (estimateNormals' fallback where they cannot be estimated).
/// With `shareSearch` the tree runs the radius search at `normalRadius` once per point and
/// answers the normals and any histogram at the same radius from it (the same neighbours, so
/// the same features, as separate searches).
struct PclNeighbourhood {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
  pcl::PointCloud<pcl::Normal>::Ptr normals;
};
PclNeighbourhood pclNeighbourhood(const LabeledCloud& cloud, double normalRadius,
                                  std::size_t& normalFallbacks, bool shareSearch);

/// FPFH-33, PFH-125 or multi-scale FPFH at `featureRadius`; a histogram that cannot be
/// computed is all zeros (counted in fm.fallbackHistograms). Cancelled between scales.
Status writeGeometryColumns(GeometryFeature geometry, const PclNeighbourhood& cloud,
                            double featureRadius, FeatureMatrix& fm, int& col, Progress* progress);

/// The context block (see FeatureConfig::context); records the fruit fit in `fm`.
void writeContextColumns(const LabeledCloud& cloud, const std::vector<Eigen::Vector3f>& hsv,
                         const PclNeighbourhood& neighbourhood, FeatureMatrix& fm, int& col);

}  // namespace peduncle::core::detail
