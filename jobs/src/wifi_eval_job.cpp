#include "vantage/jobs/wifi_eval_job.hpp"

#include <filesystem>

#include "vantage/engine/error.hpp"

namespace vantage::jobs {

using namespace localization;

void WifiEvalRequest::validate() const {
  config.validate();
  if (train_path.empty()) throw bad_input("wifi-eval needs a training file");
  if (test_path.empty() && !split)
    throw bad_input("give a test file, or hold out part of the training file (users or phones)");
  if (!test_path.empty() && split) throw bad_input("give a test file or a split of the training file, not both");
  if (split) split->validate();
}

namespace {

std::string describe(const UjiSplitSpec& s, const std::vector<UjiFold>& folds, const std::string& file) {
  const std::string key = to_string(s.key);
  std::string out;
  if (s.leave_one_out) {
    out = "leave one " + key + " out (" + std::to_string(folds.size()) + " folds)";
  } else {
    out = key + (folds.front().test_groups.size() > 1 ? "s" : "");
    for (std::size_t i = 0; i < folds.front().test_groups.size(); ++i) {
      out += i ? "," : " ";
      out += std::to_string(folds.front().test_groups[i]);
    }
    out += " held out";
    if (s.holdout.empty()) {
      out += " (test fraction ";
      out += std::to_string(s.test_fraction).substr(0, 4);
      out += ", seed ";
      out += std::to_string(s.seed);
      out += ')';
    }
  }
  out += " of ";
  out += std::filesystem::path(file).filename().string();
  return out;
}

}  // namespace

WifiEvalResult wifi_eval(Engine& engine, const WifiEvalRequest& req, const RunOptions& options) {
  req.validate();
  WifiEvalResult result;
  UjiDataset train, test;
  std::vector<UjiFold> folds;
  JobGraph g;
  const JobId read_train = g.add("read train", ResourceClass::io, {}, [&](JobContext&) {
    train = read_ujiindoorloc(req.train_path);
  });
  std::vector<JobId> inputs{read_train};
  if (!req.test_path.empty())
    inputs.push_back(g.add("read test", ResourceClass::io, {}, [&](JobContext&) {
      test = read_ujiindoorloc(req.test_path);
    }));
  const JobId split = g.add("split", ResourceClass::cpu, inputs, [&](JobContext&) {
    if (req.split) {
      folds = uji_split(train, *req.split);
      result.split = describe(*req.split, folds, req.train_path);
    } else {
      UjiFold all;
      for (std::size_t i = 0; i < train.size(); ++i) all.train.push_back(i);
      for (std::size_t i = 0; i < test.size(); ++i) all.test.push_back(i);
      folds.push_back(std::move(all));
      result.split = "separate file " + std::filesystem::path(req.test_path).filename().string();
    }
  });
  // With a split the test rows come from the training file itself.
  auto test_set = [&]() -> const UjiDataset& { return req.split ? train : test; };
  g.add("match", ResourceClass::cpu, {split}, [&](JobContext& ctx) {
    ctx.set_total(folds.size());
    result.method = evaluate_uji(train, test_set(), folds, req.config, [&ctx] { return ctx.cancelled(); });
    ctx.add_done(folds.size());
  });
  if (req.baseline)
    g.add("baseline 1-NN", ResourceClass::cpu, {split}, [&](JobContext& ctx) {
      result.baseline =
          evaluate_uji(train, test_set(), folds, WifiMatcherConfig::baseline_1nn(), [&ctx] { return ctx.cancelled(); });
    });
  result.report = engine.run(g, options);
  result.report.rethrow_if_failed();
  result.folds = folds.size();
  std::size_t sum = 0;
  for (const UjiFold& f : folds) sum += f.train.size();
  result.train_rows = folds.empty() ? 0 : sum / folds.size();
  result.regions = uji_regions(train).size();
  result.ok = true;
  return result;
}

}  // namespace vantage::jobs
