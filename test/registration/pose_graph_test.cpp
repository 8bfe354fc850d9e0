// The Ceres pose graph on synthetic graphs with exact answers: a drifted loop closes, a
// wrong edge does not bend the map under a robust loss (and does without one), priors
// alone keep the poses, bad input is named.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "vantage/engine/error.hpp"
#include "vantage/registration/pose_graph.hpp"

namespace vantage::registration {
namespace {

Pose make_pose(double x, double y, double z, double yaw, double roll = 0) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

double terr(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }
double rerr_deg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 / M_PI;
}

/// Ten poses on a circle of radius 20 m; initial estimates drift by 0.1 m and 0.5 deg a
/// step (1 m and 5 deg at the end); exact relative edges between neighbours, the loop
/// closed; information of a 1 cm / 0.05 deg measurement.
struct Loop {
  std::vector<Pose> truth;
  std::vector<PoseGraphNode> nodes;
  std::vector<PoseGraphEdge> edges;
  Loop() {
    const int n = 10;
    Pose drift = Pose::Identity();
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      truth.push_back(make_pose(20 * std::cos(a), 20 * std::sin(a), 0.1 * i, a + M_PI / 2, 0.01 * i));
      PoseGraphNode node;
      node.id = i + 1;
      node.T_world_scan = drift * truth.back();
      Matrix6d cov = Matrix6d::Zero();
      cov.diagonal() << 1, 1, 1, 0.1, 0.1, 0.1;
      node.prior_covariance = cov * (i == 0 ? 1e-6 : i);  // the start is known, the rest drifts
      nodes.push_back(node);
      drift = make_pose(0.1, 0.05, 0.01, 0.5 * M_PI / 180) * drift;
    }
    Matrix6d info = Matrix6d::Zero();
    info.diagonal() << 1e4, 1e4, 1e4, 1.3e6, 1.3e6, 1.3e6;
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      edges.push_back({static_cast<std::size_t>(i), static_cast<std::size_t>(j), truth[i].inverse() * truth[j], info});
    }
  }
  double max_terr(const PoseGraphResult& r) const {
    double m = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) m = std::max(m, terr(r.T_world_scan[i], truth[i]));
    return m;
  }
  double max_rerr(const PoseGraphResult& r) const {
    double m = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) m = std::max(m, rerr_deg(r.T_world_scan[i], truth[i]));
    return m;
  }
};

TEST(PoseGraph, DriftedLoopCloses) {
  Loop loop;
  ASSERT_GT(terr(loop.nodes.back().T_world_scan, loop.truth.back()), 1.0);
  const PoseGraphResult r = optimize_pose_graph(loop.nodes, loop.edges);
  ASSERT_TRUE(r.ok) << r.summary;
  EXPECT_LT(loop.max_terr(r), 0.005);
  EXPECT_LT(loop.max_rerr(r), 0.02);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_GT(r.iterations, 0);
  EXPECT_FALSE(r.summary.empty());
  ASSERT_EQ(r.edge_error.size(), loop.edges.size());
}

TEST(PoseGraph, OneWrongEdgeDoesNotBendTheMapUnderARobustLoss) {
  Loop loop;
  PoseGraphEdge bad = loop.edges[2];
  bad.target = 2;
  bad.source = 6;
  bad.T_target_source = loop.truth[2].inverse() * loop.truth[6] * make_pose(1.0, -0.5, 0, 0.05);
  loop.edges.push_back(bad);
  // The default, Cauchy after a Huber start, ignores the wrong edge.
  const PoseGraphResult r = optimize_pose_graph(loop.nodes, loop.edges);
  ASSERT_TRUE(r.ok) << r.summary;
  EXPECT_LT(loop.max_terr(r), 0.03);
  EXPECT_LT(loop.max_rerr(r), 0.1);
  EXPECT_TRUE(r.edge_outlier.back());
  EXPECT_GT(r.edge_error.back(), 100 * r.edge_error.front());
  // Huber only bounds its pull; no robust loss at all lets it bend the map.
  PoseGraphConfig huber, plain;
  huber.loss = RobustKernel::huber;
  plain.loss = RobustKernel::none;
  const double bent_huber = loop.max_terr(optimize_pose_graph(loop.nodes, loop.edges, huber));
  const double bent_plain = loop.max_terr(optimize_pose_graph(loop.nodes, loop.edges, plain));
  EXPECT_GT(bent_plain, 0.2);
  EXPECT_LT(bent_huber, 0.7 * bent_plain);
}

TEST(PoseGraph, PriorsAloneKeepThePosesAndFixedNodesStay) {
  Loop loop;
  PoseGraphResult r = optimize_pose_graph(loop.nodes, {});
  ASSERT_TRUE(r.ok);
  for (std::size_t i = 0; i < loop.nodes.size(); ++i) EXPECT_LT(terr(r.T_world_scan[i], loop.nodes[i].T_world_scan), 1e-9);
  // Without priors a fixed node holds the gauge; the others follow the edges exactly.
  loop.nodes[3].fixed = true;
  loop.nodes[3].T_world_scan = loop.truth[3];
  PoseGraphConfig c;
  c.use_priors = false;
  r = optimize_pose_graph(loop.nodes, loop.edges, c);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.T_world_scan[3].matrix(), loop.truth[3].matrix());
  EXPECT_LT(loop.max_terr(r), 1e-6);
}

TEST(PoseGraph, BadInputIsNamed) {
  Loop loop;
  auto edges = loop.edges;
  edges[0].source = 99;
  EXPECT_THROW(optimize_pose_graph(loop.nodes, edges), Error);
  auto nodes = loop.nodes;
  nodes[4].prior_covariance = Matrix6d::Zero();
  try {
    optimize_pose_graph(nodes, loop.edges);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("scan 5"), std::string::npos) << e.what();
  }
  edges = loop.edges;
  edges[1].information(0, 1) = 5;  // not symmetric
  EXPECT_THROW(optimize_pose_graph(loop.nodes, edges), Error);
  PoseGraphConfig c;
  c.loss_scale = 0;
  EXPECT_THROW(c.validate(), Error);
}

}  // namespace
}  // namespace vantage::registration
