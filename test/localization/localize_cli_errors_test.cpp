// `vantage localize build-db|eval|coverage`: bad input exits 2 naming the file and
// leaves nothing behind; the database format round-trips and rejects damage.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "vantage/engine/error.hpp"
#include "vantage/localization/localization_db.hpp"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using localization::LocalizationDb;

const std::string kQuad = std::string(VANTAGE_SOURCE_DIR) + "/examples/quad";

LocalizationDb tiny_db() {
  LocalizationDb db;
  db.site = "somewhere";
  db.image_width = 4;
  db.image_height = 2;
  db.regions = {"north", "south"};
  db.access_points = {"ap-1", "ap-2", "ap-3"};
  for (int i = 0; i < 3; ++i) {
    localization::DbSample s;
    s.region = i % 2;
    s.x = 1.5 * i;
    s.y = -2.25 * i;
    s.heading = 0.1 * i;
    s.rssi = {-50.0f - i, static_cast<float>(localization::kMissingRssi), -70.5f};
    for (int p = 0; p < 4 * 2 * 3; ++p) s.image.push_back(static_cast<std::uint8_t>(p * 10 + i));
    db.samples.push_back(s);
  }
  return db;
}

TEST(LocalizeDb, RoundTripsExactly) {
  test::TempDir dir;
  const LocalizationDb db = tiny_db();
  localization::write_localization_db(dir.file("a.db"), db);
  const LocalizationDb back = localization::read_localization_db(dir.file("a.db"));
  EXPECT_EQ(back.regions, db.regions);
  EXPECT_EQ(back.access_points, db.access_points);
  EXPECT_EQ(back.site, db.site);
  ASSERT_EQ(back.samples.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.samples[i].region, db.samples[i].region);
    EXPECT_EQ(back.samples[i].x, db.samples[i].x);
    EXPECT_EQ(back.samples[i].y, db.samples[i].y);
    EXPECT_EQ(back.samples[i].heading, db.samples[i].heading);
    EXPECT_EQ(back.samples[i].rssi, db.samples[i].rssi);
    EXPECT_EQ(back.samples[i].image, db.samples[i].image);
  }
}

TEST(LocalizeDb, DamageIsBadInputNamingTheFile) {
  test::TempDir dir;
  const std::string path = dir.file("a.db");
  localization::write_localization_db(path, tiny_db());
  fs::resize_file(path, fs::file_size(path) - 5);  // truncated
  try {
    localization::read_localization_db(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  test::write_text(path, "vantage-localization-db 1\nsite x\nimage 4 two\n");
  EXPECT_THROW(localization::read_localization_db(path), Error);
  LocalizationDb bad = tiny_db();
  bad.samples[1].region = 5;
  EXPECT_THROW(localization::write_localization_db(dir.file("b.db"), bad), Error);
  EXPECT_FALSE(fs::exists(dir.file("b.db")));
}

TEST(LocalizeCli, MissingSiteOrDbExitsTwoNamingTheFile) {
  test::TempDir dir;
  const std::string missing = dir.file("no-such-site");
  auto r = test::run_vantage("localize build-db '" + missing + "' -o '" + dir.file("x.db") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-site"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("x.db")));

  const std::string junk = dir.file("junk.db");
  test::write_text(junk, "not a database\n");
  r = test::run_vantage("localize eval '" + kQuad + "' --db '" + junk + "' --samples 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("junk.db"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not a localization database"), std::string::npos) << r.err;

  r = test::run_vantage("localize eval '" + kQuad + "' --db '" + dir.file("none.db") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.db"), std::string::npos) << r.err;

  r = test::run_vantage("localize coverage '" + missing + "' -o '" + dir.file("w.png") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-site"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("w.png")));
}

TEST(LocalizeCli, DbOfAnotherSiteAndBadFlagsExitTwo) {
  test::TempDir dir;
  const std::string db = dir.file("tiny.db");
  localization::write_localization_db(db, tiny_db());
  auto r = test::run_vantage("localize eval '" + kQuad + "' --db '" + db + "' --samples 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("other regions"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tiny.db"), std::string::npos) << r.err;

  r = test::run_vantage("localize eval '" + kQuad + "' --db '" + db + "' --lighting teatime");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("teatime"), std::string::npos) << r.err;
  r = test::run_vantage("localize coverage '" + kQuad + "' -o '" + dir.file("w.png") + "' --metric loudest");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.file("w.png")));
  // A folder that does not exist: nothing written, the path named.
  r = test::run_vantage("localize build-db '" + kQuad + "' -o '" + dir.file("no/dir/x.db") + "' --spacing 40");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no/dir/x.db"), std::string::npos) << r.err;
}

TEST(LocalizeCli, HelpDocumentsEveryFlag) {
  for (const char* sub : {"build-db", "eval", "coverage"}) {
    const auto r = test::run_vantage(std::string("localize ") + sub + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("--json"), std::string::npos) << sub;
  }
}

}  // namespace
}  // namespace vantage
