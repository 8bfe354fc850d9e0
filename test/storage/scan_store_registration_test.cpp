// Schema version 2 of the scan store: the initial pose's covariance, the registration
// record, and the in-place upgrade of a version-1 store.
#include <sqlite3.h>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage {
namespace {

using test::TempDir;

PointCloud three_points() {
  PointCloud c;
  for (float v : {1.f, 2.f, 3.f}) {
    c.x.push_back(v);
    c.y.push_back(-v);
    c.z.push_back(0.5f * v);
  }
  return c;
}

void sql(const std::string& path, const std::string& statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &err), SQLITE_OK)
      << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

PoseCovariance some_covariance() {
  PoseCovariance c = PoseCovariance::Zero();
  c.diagonal() << 0.04, 0.09, 0.0025, 1e-4, 1e-4, 3e-3;
  c(0, 1) = c(1, 0) = 0.01;
  c(0, 5) = c(5, 0) = -2e-4;
  return c;
}

TEST(ScanStoreSchema2, CovarianceOfTheInitialPoseRoundTrips) {
  TempDir dir;
  const auto path = dir.file("site.vantage");
  std::int64_t with, without;
  {
    ScanStore store(path, {.create_if_missing = true});
    ScanMetadata meta{.name = "with"};
    meta.covariance = some_covariance();
    with = store.add_scan(meta, three_points());
    without = store.add_scan({.name = "without"}, three_points());
  }
  ScanStore store(path, {.read_only = true});
  ASSERT_TRUE(store.scan(with).meta.covariance.has_value());
  EXPECT_EQ(*store.scan(with).meta.covariance, some_covariance());  // bit-exact
  EXPECT_FALSE(store.scan(without).meta.covariance.has_value());
  EXPECT_EQ(store.scan(without).registration.status, RegistrationStatus::unregistered);
}

TEST(ScanStoreSchema2, AnAsymmetricOrNegativeCovarianceIsRejectedNamingTheScan) {
  TempDir dir;
  ScanStore store(dir.file("site.vantage"), {.create_if_missing = true});
  ScanMetadata meta{.name = "lopsided"};
  meta.covariance = some_covariance();
  (*meta.covariance)(0, 1) = 0.5;
  try {
    store.add_scan(meta, three_points());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("'lopsided'"), std::string::npos) << e.what();
  }
  meta.covariance = some_covariance();
  (*meta.covariance)(2, 2) = -1;
  EXPECT_THROW(store.add_scan(meta, three_points()), Error);
  EXPECT_TRUE(store.scans().empty());  // nothing half-added
}

TEST(ScanStoreSchema2, RegistrationRecordKeepsTheInitialPoseAndAFailureKeepsTheOldPose) {
  TempDir dir;
  ScanStore store(dir.file("site.vantage"), {.create_if_missing = true});
  const Pose initial = parse_pose("1,2,0,0,0,0,1", "test");
  const std::int64_t id = store.add_scan({.name = "s", .T_world_scan = initial}, three_points());
  const Pose registered = parse_pose("1.1,2.05,0,0,0,0.0087265,0.9999619", "test");
  store.set_registration(id, registered,
                         {.status = RegistrationStatus::registered, .rmse = 0.012,
                          .inlier_fraction = 0.83, .iterations = 14, .reference = 7,
                          .note = "against the model"});
  ScanInfo info = store.scan(id);
  EXPECT_TRUE(info.meta.T_world_scan.isApprox(initial, 1e-12));
  ASSERT_TRUE(info.T_world_scan_registered.has_value());
  EXPECT_TRUE(info.T_world_scan_registered->isApprox(registered, 1e-12));
  EXPECT_EQ(info.registration.status, RegistrationStatus::registered);
  EXPECT_DOUBLE_EQ(info.registration.rmse, 0.012);
  EXPECT_DOUBLE_EQ(info.registration.inlier_fraction, 0.83);
  EXPECT_EQ(info.registration.iterations, 14);
  EXPECT_EQ(info.registration.reference, 7);
  EXPECT_EQ(info.registration.note, "against the model");

  store.set_registration(id, std::nullopt,
                         {.status = RegistrationStatus::failed, .inlier_fraction = 0.05,
                          .note = "too little overlap (0.05)"});
  info = store.scan(id);
  EXPECT_EQ(info.registration.status, RegistrationStatus::failed);
  EXPECT_EQ(info.registration.note, "too little overlap (0.05)");
  ASSERT_TRUE(info.T_world_scan_registered.has_value());
  EXPECT_TRUE(info.T_world_scan_registered->isApprox(registered, 1e-12));
  EXPECT_STREQ(to_string(RegistrationStatus::failed), "failed");

  EXPECT_THROW(store.set_registration(999, registered, {}), Error);
}

// A version-1 store as the previous release wrote it: the same tables without the
// columns version 2 added.
void downgrade_to_version_1(const std::string& path) {
  for (const char* column : {"init_cov", "reg_status", "reg_rmse", "reg_inlier_fraction",
                             "reg_iterations", "reg_reference", "reg_note"}) {
    sql(path, std::string("ALTER TABLE scans DROP COLUMN ") + column);
  }
  sql(path, "UPDATE meta SET value = '1' WHERE key = 'schema_version'; PRAGMA user_version = 1");
}

TEST(ScanStoreSchema2, AVersion1StoreReadsAsIsReadOnlyAndUpgradesWhenOpenedForWriting) {
  TempDir dir;
  const auto path = dir.file("site.vantage");
  std::int64_t id;
  {
    ScanStore store(path, {.create_if_missing = true});
    id = store.add_scan({.name = "old"}, three_points());
    store.set_registered_pose(id, parse_pose("0.5,0,0,0,0,0,1", "test"));
  }
  downgrade_to_version_1(path);
  {
    ScanStore store(path, {.read_only = true});
    EXPECT_EQ(store.schema_version(), 1);
    const ScanInfo info = store.scan(id);
    EXPECT_EQ(info.meta.name, "old");
    EXPECT_FALSE(info.meta.covariance.has_value());
    // A registered pose without a record reads as registered.
    EXPECT_EQ(info.registration.status, RegistrationStatus::registered);
    EXPECT_EQ(store.read_scan(id).size(), 3u);
  }
  {
    ScanStore store(path);
    EXPECT_EQ(store.schema_version(), 2);
    ScanMetadata meta{.name = "new"};
    meta.covariance = some_covariance();
    const std::int64_t id2 = store.add_scan(meta, three_points());
    EXPECT_EQ(*store.scan(id2).meta.covariance, some_covariance());
    EXPECT_EQ(store.scan(id).meta.name, "old");
    EXPECT_TRUE(store.check().ok());
  }
}

}  // namespace
}  // namespace vantage
