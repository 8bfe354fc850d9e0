#pragma once
// The two Voronoi constructions behind the roadmap (private header; Boost.Polygon stays
// in roadmap_voronoi.cpp). Both return the finite primary edges of the diagram whose two
// ends keep at least `min_clearance` from their generating sites (an upper bound on the
// edge's clearance, so nothing that could survive elimination is lost), as polylines in
// metres with the distance of every polyline point to its generating sites.
#include <cstdint>
#include <vector>

#include "roadmap_index.hpp"

namespace vantage::planning {

struct VoronoiEdge {
  std::uint32_t a = 0, b = 0;       ///< indices into VoronoiDiagram::vertices
  std::vector<Point2> polyline;     ///< metres, vertices[a] ... vertices[b]
  std::vector<double> site_dist;    ///< metres, per polyline point
};

struct VoronoiDiagram {
  std::vector<Point2> vertices;     ///< metres
  std::vector<VoronoiEdge> edges;
  std::size_t sites = 0;            ///< input sites (segments or points) after clean-up
};

/// Exact segment Voronoi diagram of `boundary` (coordinates snapped to millimetres and
/// split where they cross), parabolic arcs cut into pieces of at most `arc_step` metres.
VoronoiDiagram segment_voronoi(const std::vector<Segment2>& boundary, double arc_step,
                               double min_clearance);

/// Ordinary Voronoi diagram of the boundary sampled every `spacing` metres (seed
/// section 4.2.2, Fig. 7-8).
VoronoiDiagram point_voronoi(const std::vector<Segment2>& boundary, double spacing,
                             double min_clearance);

}  // namespace vantage::planning
