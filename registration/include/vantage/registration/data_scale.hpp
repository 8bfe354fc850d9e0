#pragma once
// Registration at the data's own scale. The defaults of IcpConfig, BatchConfig and
// PoseGraphConfig are for street-scale laser scans: metres, tens of metres across,
// points centimetres to decimetres apart. Real scans come at every scale: the Stanford
// bunny scans are a 0.15 m object with points 0.5-1 mm apart, and with the street
// schedule (a 0.08 m finest voxel) it is a few dozen points and every pair fails. So
// a command whose user set no distance measures the scans and shrinks every distance
// by the same factor; street-scale data keeps the defaults exactly.
#include <vector>

#include "vantage/registration/batch.hpp"
#include "vantage/registration/icp.hpp"
#include "vantage/registration/incremental.hpp"
#include "vantage/storage/point_cloud.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage::registration {

/// Scans at least this far across (bounding-box diagonal, metres) are street scale.
inline constexpr double kStreetExtent = 20.0;

struct DataScale {
  double extent = 0;   ///< metres: the median bounding-box diagonal of the scans
  double spacing = 0;  ///< metres: median distance from a point to its nearest (0: not measured)
  /// What every default distance is multiplied by: 1 at street scale, else
  /// extent / kStreetExtent, raised so that the finest correspondence distance is at least
  /// three point spacings.
  double factor = 1;
};

/// From the scans' boxes (scanner frame) alone: the extent and, when it is street scale,
/// factor 1 (spacing not measured). Otherwise call measure_spacing as well.
DataScale scale_of_boxes(const std::vector<BoundingBox>& boxes);

/// `scale` with its spacing measured on `clouds` (the median over a sample of about 256
/// points of each, of at most 8 clouds spread over the list) and its factor set.
/// Does nothing at street scale.
DataScale with_spacing(DataScale scale, const std::vector<const PointCloud*>& clouds);

/// The scale of a store's scans (`infos`, as ScanStore::scans() lists them): from their
/// boxes, and the spacing of at most 8 scans spread over the list when it is not street scale.
DataScale scale_of_store(const ScanStore& store, const std::vector<ScanInfo>& infos);

/// The configurations with every distance multiplied by scale.factor: the levels' voxels
/// and correspondence distances, the convergence step, the information's sigma floor,
/// the edge floors and the default prior sigma of a pose without covariance, the pair
/// distance. Counts, fractions and angles stay. Identical at factor 1.
IcpConfig scaled(IcpConfig config, const DataScale& scale);
BatchConfig scaled(BatchConfig config, const DataScale& scale);
IncrementalConfig scaled(IncrementalConfig config, const DataScale& scale);

}  // namespace vantage::registration
