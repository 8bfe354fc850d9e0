// The scan store: round trips, transactions, schema and corruption errors,
// concurrent readers beside a writer.
#include <sqlite3.h>

#include <fstream>
#include <random>
#include <thread>

#include "point_io_test_support.hpp"
#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/storage/scan_store.hpp"

namespace vantage {
namespace {

using test::expect_same;
using test::TempDir;

PointCloud random_cloud(std::size_t n, unsigned seed, bool intensity, bool normals) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(u(rng) * 0.1f);
    if (intensity) c.intensity.push_back(std::abs(u(rng)));
    if (normals) {
      Eigen::Vector3f v(u(rng), u(rng), u(rng));
      v.normalize();
      c.nx.push_back(v.x());
      c.ny.push_back(v.y());
      c.nz.push_back(v.z());
    }
  }
  return c;
}

template <class F>
std::string bad_input_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return {};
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

StoreOptions create(std::uint32_t chunk = 65536) {
  StoreOptions o;
  o.create_if_missing = true;
  o.chunk_size = chunk;
  return o;
}

TEST(ScanStore, RoundTripAcrossChunksKeepsEveryFieldAndTheRecord) {
  TempDir dir;
  const auto path = dir.file("site.vantage");
  const PointCloud cloud = random_cloud(10'500, 1, true, true);
  ScanMetadata meta;
  meta.name = "scan-a";
  meta.sensor = "sim lidar";
  meta.acquired_at = 1765000000.25;
  meta.T_world_scan = parse_pose("1,2,3,0,0,0.7071068,0.7071068", "test");
  std::int64_t id;
  {
    ScanStore store(path, create(1000));
    id = store.add_scan(meta, cloud);
  }
  ScanStore store(path, {.read_only = true});
  EXPECT_EQ(store.schema_version(), kStoreSchemaVersion);
  const ScanInfo info = store.scan(id);
  EXPECT_EQ(info.meta.name, "scan-a");
  EXPECT_EQ(info.meta.sensor, "sim lidar");
  EXPECT_DOUBLE_EQ(info.meta.acquired_at, 1765000000.25);
  EXPECT_TRUE(info.meta.T_world_scan.isApprox(meta.T_world_scan, 1e-12));
  EXPECT_FALSE(info.T_world_scan_registered.has_value());
  EXPECT_EQ(info.point_count, 10'500u);
  EXPECT_EQ(info.chunk_count, 11u);
  EXPECT_TRUE(info.has_intensity);
  EXPECT_TRUE(info.has_normals);
  const BoundingBox box = BoundingBox::of(cloud);
  EXPECT_TRUE(info.bbox.min.isApprox(box.min));
  EXPECT_TRUE(info.bbox.max.isApprox(box.max));
  expect_same(store.read_scan(id), cloud);

  std::vector<std::uint32_t> seen;
  std::size_t points = 0;
  store.for_each_chunk(id, [&](std::uint32_t c, const PointCloud& chunk) {
    seen.push_back(c);
    points += chunk.size();
    EXPECT_LE(chunk.size(), 1000u);
  });
  EXPECT_EQ(seen.size(), 11u);
  EXPECT_EQ(seen.back(), 10u);
  EXPECT_EQ(points, 10'500u);
  EXPECT_TRUE(store.check().ok());
}

TEST(ScanStore, PerPointTimesRoundTripWithAndWithoutTheOtherFields) {
  TempDir dir;
  ScanStore store(dir.file("site.vantage"), create(700));
  for (int fields = 0; fields < 4; ++fields) {
    PointCloud cloud = random_cloud(2'000, 7 + fields, fields & 1, fields & 2);
    for (std::size_t i = 0; i < cloud.size(); ++i) cloud.time.push_back(1e-5f * static_cast<float>(i));
    const std::int64_t id = store.add_scan({}, cloud);
    const ScanInfo info = store.scan(id);
    EXPECT_TRUE(info.has_time);
    EXPECT_EQ(info.has_intensity, (fields & 1) != 0);
    expect_same(store.read_scan(id), cloud);
  }
  EXPECT_TRUE(store.check().ok());
  // A scan's chunks carry the same fields: time in one append and not the next is refused.
  PointCloud timed = random_cloud(10, 1, false, false), plain = timed;
  timed.time.assign(10, 0.5f);
  ScanWriter w = store.begin_scan({});
  w.append(timed);
  EXPECT_THROW(w.append(plain), Error);
  PointCloud ragged = timed;
  ragged.time.pop_back();
  EXPECT_FALSE(ragged.consistent());
}

TEST(ScanStore, StreamingWriterEqualsOneShotAdd) {
  TempDir dir;
  ScanStore store(dir.file("s.vantage"), create(777));
  const PointCloud cloud = random_cloud(5000, 2, false, false);
  ScanWriter w = store.begin_scan({.name = "streamed"});
  for (std::size_t begin = 0; begin < cloud.size();) {
    const std::size_t end = std::min(cloud.size(), begin + 123 + begin % 1000);
    PointCloud part;
    part.append(cloud, begin, end);
    w.append(part);
    begin = end;
  }
  const auto id = w.commit();
  expect_same(store.read_scan(id), cloud);
  EXPECT_EQ(store.scan(id).chunk_count, (5000u + 776u) / 777u);
}

TEST(ScanStore, UncommittedWriterAndTransactionLeaveNothing) {
  TempDir dir;
  ScanStore store(dir.file("s.vantage"), create(100));
  store.add_scan({.name = "kept"}, random_cloud(300, 3, false, false));
  {
    ScanWriter w = store.begin_scan({.name = "abandoned"});
    w.append(random_cloud(1000, 4, false, false));
  }
  {
    ScanStore::Transaction tx(store);
    store.add_scan({.name = "batch-1"}, random_cloud(200, 5, false, false));
    store.add_scan({.name = "batch-2"}, random_cloud(200, 6, false, false));
  }  // not committed
  ASSERT_EQ(store.scans().size(), 1u);
  EXPECT_EQ(store.scans()[0].meta.name, "kept");
  {
    ScanStore::Transaction tx(store);
    store.add_scan({.name = "batch-1"}, random_cloud(200, 5, false, false));
    store.add_scan({.name = "batch-2"}, random_cloud(200, 6, false, false));
    tx.commit();
  }
  EXPECT_EQ(store.scans().size(), 3u);
  EXPECT_TRUE(store.check().ok());
}

TEST(ScanStore, RejectsNonFinitePointsNamingTheScanAndPoint) {
  TempDir dir;
  ScanStore store(dir.file("s.vantage"), create());
  PointCloud c = random_cloud(10, 7, false, false);
  c.y[4] = std::numeric_limits<float>::quiet_NaN();
  const auto msg = bad_input_message([&] { store.add_scan({.name = "nan"}, c); });
  EXPECT_NE(msg.find("point 4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("scan 1"), std::string::npos) << msg;
  EXPECT_TRUE(store.scans().empty());
}

TEST(ScanStore, RegisteredPoseAndCheckpointsPersist) {
  TempDir dir;
  const auto path = dir.file("s.vantage");
  const Pose reg = parse_pose("10,-2,0.5,0,0,0.3826834,0.9238795", "test");
  {
    ScanStore store(path, create());
    const auto id = store.add_scan({.name = "a"}, random_cloud(10, 8, false, false));
    store.set_registered_pose(id, reg);
    store.put_checkpoint("mission", "step 3");
    store.put_checkpoint("mission", std::string("step 4\0binary", 13));
    EXPECT_TRUE(bad_input_message([&] { store.set_registered_pose(99, reg); })
                    .find("scan 99") != std::string::npos);
  }
  ScanStore store(path);
  ASSERT_TRUE(store.scan(1).T_world_scan_registered.has_value());
  EXPECT_TRUE(store.scan(1).T_world_scan_registered->isApprox(reg, 1e-12));
  EXPECT_EQ(store.checkpoint("mission"), std::string("step 4\0binary", 13));
  EXPECT_FALSE(store.checkpoint("other").has_value());
}

TEST(ScanStore, OpeningSomethingElseNamesTheFileAndTheFault) {
  TempDir dir;
  const auto missing = dir.file("missing.vantage");
  auto msg = bad_input_message([&] { ScanStore s(missing); });
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such store"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(missing));

  const auto text = dir.file("notes.txt");
  test::write_text(text, std::string(4096, 'x'));
  msg = bad_input_message([&] { ScanStore s(text); });
  EXPECT_NE(msg.find("not a Vantage store"), std::string::npos) << msg;
  EXPECT_NE(msg.find(text), std::string::npos) << msg;

  const auto other = dir.file("other.db");
  sql(other, "CREATE TABLE t(x)");
  msg = bad_input_message([&] { ScanStore s(other); });
  EXPECT_NE(msg.find("another application"), std::string::npos) << msg;

  const auto newer = dir.file("newer.vantage");
  { ScanStore s(newer, create()); }
  sql(newer, "PRAGMA user_version = 7");
  msg = bad_input_message([&] { ScanStore s(newer); });
  EXPECT_NE(msg.find("schema version 7 is newer"), std::string::npos) << msg;
  EXPECT_NE(msg.find(newer), std::string::npos) << msg;
}

TEST(ScanStore, CorruptChunkIsNamedOnReadAndByCheck) {
  TempDir dir;
  const auto path = dir.file("s.vantage");
  std::int64_t id;
  {
    ScanStore store(path, create(100));
    store.add_scan({.name = "fine"}, random_cloud(250, 9, false, false));
    id = store.add_scan({.name = "hit"}, random_cloud(450, 10, true, false));
  }
  // Flip bits in the middle of chunk 2 of the second scan.
  sql(path, "UPDATE chunks SET data = substr(data, 1, 20) || x'DEADBEEF' || "
            "substr(data, 25) WHERE scan_id = " + std::to_string(id) + " AND idx = 2");
  ScanStore store(path);
  const auto msg = bad_input_message([&] { store.read_scan(id); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("scan 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("chunk 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("checksum mismatch"), std::string::npos) << msg;
  const auto report = store.check();
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_NE(report.problems[0].find("chunk 2"), std::string::npos);
  EXPECT_EQ(report.scans, 2u);
  EXPECT_EQ(store.read_scan(1).size(), 250u);  // the other scan is untouched

  sql(path, "DELETE FROM chunks WHERE scan_id = 1 AND idx = 1");
  const auto gap = bad_input_message([&] { store.read_scan(1); });
  EXPECT_NE(gap.find("chunk 1"), std::string::npos) << gap;
}

// Issue 17: the scans table is not covered by the chunk checksums; its counts sized
// a reserve() (std::length_error, exit 1) and were cast without a range check.
TEST(ScanStore, DamagedScanRecordIsNamedNotTrustedForAllocation) {
  const std::pair<const char*, const char*> cases[] = {
      {"point_count = 9223372036854775807", "point_count is 9223372036854775807, not a whole number in 0..500"},
      {"point_count = -5", "point_count is -5"},
      {"point_count = 'many'", "point_count is many"},
      {"chunk_count = -1", "chunk_count is -1"},
      {"chunk_count = 4294967296", "chunk_count is 4294967296"},
      {"chunk_size = 0", "chunk_size is 0, not a whole number in 1..16777216"},
      {"chunk_size = 2.5", "chunk_size is 2.5"},
      {"fields = 99", "fields is 99, not a whole number in 0..7"},
      {"init_qx = 0, init_qy = 0, init_qz = 0, init_qw = 0", "the initial pose is not a finite translation"},
  };
  for (const auto& [damage, expected] : cases) {
    TempDir dir;
    const auto path = dir.file("s.vantage");
    {
      ScanStore store(path, create(100));
      store.add_scan({.name = "hit"}, random_cloud(450, 10, false, false));
      store.add_scan({.name = "fine"}, random_cloud(250, 9, false, false));
    }
    sql(path, std::string("UPDATE scans SET ") + damage + " WHERE id = 1");
    ScanStore store(path);
    const auto msg = bad_input_message([&] { store.read_scan(1); });
    EXPECT_NE(msg.find(path + ", scan 1: damaged scan record: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg << " / " << expected;
    // check() names the scan and still checks the others.
    const auto report = store.check();
    ASSERT_EQ(report.problems.size(), 1u) << damage;
    EXPECT_NE(report.problems[0].find("scan 1: damaged scan record"), std::string::npos) << report.problems[0];
    EXPECT_EQ(report.points, 250u);
    const test::CommandResult r = test::run_vantage("store ls '" + path + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("scan 1: damaged scan record"), std::string::npos) << r.err;
  }
}

// The record's counts against the chunk rows: a point_count the chunks do not hold
// is reserved no further than the chunks go and named by check(); a chunk row that
// claims more points than the scan's chunk size is a damaged chunk.
TEST(ScanStore, CountsAreVerifiedAgainstTheChunks) {
  TempDir dir;
  const auto path = dir.file("s.vantage");
  {
    ScanStore store(path, create(100));
    store.add_scan({.name = "a"}, random_cloud(450, 10, false, false));
  }
  sql(path, "UPDATE scans SET point_count = 480 WHERE id = 1");
  {
    ScanStore store(path);
    const auto msg = bad_input_message([&] { store.read_scan(1); });
    EXPECT_NE(msg.find("scan 1: scan is incomplete: 5 of 5 chunks, 450 of 480 points"), std::string::npos) << msg;
    const auto report = store.check();
    ASSERT_EQ(report.problems.size(), 1u);
    EXPECT_NE(report.problems[0].find("450 of 480 points"), std::string::npos) << report.problems[0];
    const test::CommandResult r = test::run_vantage("store check '" + path + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("450 of 480 points"), std::string::npos) << r.err;
  }
  sql(path, "UPDATE scans SET point_count = 450 WHERE id = 1");
  sql(path, "UPDATE chunks SET point_count = 1000000000000 WHERE scan_id = 1 AND idx = 3");
  ScanStore store(path);
  const auto msg = bad_input_message([&] { store.read_scan(1); });
  EXPECT_NE(msg.find("scan 1, chunk 3: damaged chunk: it claims 1000000000000 points, outside 0..100"),
            std::string::npos)
      << msg;
}

TEST(ScanStore, ValidatesOptionsNamingTheField) {
  StoreOptions o;
  o.chunk_size = 0;
  EXPECT_NE(bad_input_message([&] { o.validate(); }).find("chunk_size"), std::string::npos);
  o = {};
  o.compression_level = 40;
  EXPECT_NE(bad_input_message([&] { o.validate(); }).find("compression_level"),
            std::string::npos);
}

TEST(ScanStore, ConcurrentReadersSeeOnlyWholeScansWhileOneWriterAdds) {
  TempDir dir;
  const auto path = dir.file("s.vantage");
  { ScanStore s(path, create(500)); }
  constexpr int kScans = 24;
  std::atomic<bool> done{false};
  std::atomic<int> reads{0};
  std::thread writer([&] {
    ScanStore store(path, create(500));
    for (int i = 0; i < kScans; ++i) {
      store.add_scan({.name = std::to_string(i)},
                     random_cloud(1000 + 97 * static_cast<std::size_t>(i), 100 + i, i % 2, false));
    }
    done = true;
  });
  std::vector<std::thread> readers;
  std::vector<std::string> failures(3);
  for (int r = 0; r < 3; ++r) {
    readers.emplace_back([&, r] {
      try {
        ScanStore store(path, {.read_only = true});
        bool last_round = false;
        while (!last_round) {
          last_round = done.load();
          for (const auto& s : store.scans()) {
            const int i = std::stoi(s.meta.name);
            const PointCloud expect =
                random_cloud(1000 + 97 * static_cast<std::size_t>(i), 100 + i, i % 2, false);
            const PointCloud got = store.read_scan(s.id);
            if (got.x != expect.x || got.intensity != expect.intensity) {
              failures[r] = "scan " + s.meta.name + " differs";
              return;
            }
            ++reads;
          }
        }
      } catch (const std::exception& e) {
        failures[r] = e.what();
      }
    });
  }
  writer.join();
  for (auto& t : readers) t.join();
  for (const auto& f : failures) EXPECT_EQ(f, "");
  EXPECT_GE(reads.load(), 3 * kScans);  // each reader's last round saw every scan
  EXPECT_EQ(ScanStore(path).scans().size(), static_cast<std::size_t>(kScans));
}

}  // namespace
}  // namespace vantage
