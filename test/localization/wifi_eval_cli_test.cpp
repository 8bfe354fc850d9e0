// `vantage localize wifi-eval`: JSON keys, the held-out splits and the exit statuses of
// bad input (issue 6, "Real data").
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "wifi_uji_fixture.hpp"

namespace vantage {
namespace {

using test::run_vantage;
using test::TempDir;

struct ToyFiles {
  TempDir dir;
  std::string all, train, test;
  ToyFiles() : all(dir.file("all.csv")), train(dir.file("train.csv.gz")), test(dir.file("test.csv")) {
    std::vector<test::UjiRow> rows = test::uji_toy_rows(), a, b;
    for (const auto& r : rows) (r.phone == 1 ? a : b).push_back(r);
    test::write_text(all, test::uji_text(rows));
    test::write_gz(train, test::uji_text(a));
    test::write_text(test, test::uji_text(b));
  }
};

TEST(WifiEvalCli, PrintsTheScoresAsJson) {
  ToyFiles f;
  const auto r = run_vantage("localize wifi-eval --train " + f.train + " --test " + f.test + " --k 3 --baseline --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"building_hit", "floor_hit", "region_hit", "mean_error_m", "test_rows"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["test_rows"].get<int>(), 12);
  EXPECT_DOUBLE_EQ(j["region_hit"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["building_hit"].get<double>(), 1.0);
  EXPECT_LT(j["mean_error_m"].get<double>(), 10.0);
  EXPECT_EQ(j["config"]["k"].get<int>(), 3);
  EXPECT_EQ(j["regions"].get<int>(), 4);
  ASSERT_TRUE(j.contains("baseline"));
  EXPECT_EQ(j["baseline"]["test_rows"].get<int>(), 12);
  EXPECT_TRUE(j["baseline"].contains("region_hit"));
}

TEST(WifiEvalCli, HoldsOutPhonesOrUsersOfOneFile) {
  ToyFiles f;
  auto r = run_vantage("localize wifi-eval --train " + f.all + " --holdout phone=2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["test_rows"].get<int>(), 12);
  EXPECT_EQ(j["train_rows"].get<int>(), 12);
  EXPECT_EQ(j["split"].get<std::string>(), "phone 2 held out of all.csv");
  r = run_vantage("localize wifi-eval --train " + f.all + " --leave-one-out user --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["test_rows"].get<int>(), 24);  // every row once
  EXPECT_EQ(j["folds"].get<int>(), 2);
  r = run_vantage("localize wifi-eval --train " + f.all + " --split-by phone --test-fraction 0.5 --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("12 test rows"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("building"), std::string::npos) << r.out;
}

TEST(WifiEvalCli, BadInputExitsTwoNamingFileAndLine) {
  ToyFiles f;
  auto r = run_vantage("localize wifi-eval --train " + f.dir.file("nope.csv.gz") + " --test " + f.test);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("vantage: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nope.csv.gz"), std::string::npos) << r.err;

  std::string text = test::uji_text(test::uji_toy_rows());
  const auto third = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);  // end of line 3
  text.insert(third, ",7");  // one column too many on line 3
  test::write_text(f.dir.file("bad.csv"), text);
  r = run_vantage("localize wifi-eval --train " + f.train + " --test " + f.dir.file("bad.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected 25 columns, found 26"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  for (const std::string& args : {std::string("--train ") + f.all,                        // no test, no split
                                  "--train " + f.all + " --test " + f.test + " --holdout phone=2",
                                  "--train " + f.all + " --holdout phone=9",              // no such phone
                                  "--train " + f.all + " --holdout tablet=1",
                                  "--train " + f.all + " --holdout phone=x",
                                  "--train " + f.all + " --leave-one-out floor",
                                  "--train " + f.all + " --test " + f.test + " --k 0",
                                  "--train " + f.all + " --test " + f.test + " --distance cosine",
                                  "--train " + f.all + " --test " + f.test + " --representation raw"}) {
    r = run_vantage("localize wifi-eval " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("vantage: error:"), std::string::npos) << args << "\n" << r.err;
  }
}

TEST(WifiEvalCli, HelpDocumentsEveryFlag) {
  const auto r = run_vantage("localize wifi-eval --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--train", "--test", "--holdout", "--split-by", "--test-fraction", "--seed",
                           "--leave-one-out", "--k", "--representation", "--distance", "--weight-power", "--smoothing",
                           "--missing-dbm", "--baseline", "--json"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace vantage
