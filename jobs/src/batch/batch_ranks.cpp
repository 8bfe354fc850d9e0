// The processes of `mpirun -np N vantage batch` (batch_ranks.hpp).
#include "batch_ranks.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <numeric>

#include "vantage/engine/error.hpp"

#if VANTAGE_WITH_MPI
#include <mpi.h>
#endif

namespace vantage::jobs::batch {

namespace {

#if VANTAGE_WITH_MPI
// Launched by a process manager (Open MPI's mpirun, MPICH's hydra, PMIx): only then is
// MPI started, so that a plain `vantage batch` needs no launcher.
bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

void finalize() {
  int done = 0;
  MPI_Finalized(&done);
  if (!done) MPI_Finalize();
}
#endif

// Bytes of plain values, in order.
struct Writer {
  std::string out;
  template <class T>
  void put(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_text(const std::string& s) {
    put<std::uint64_t>(s.size());
    out += s;
  }
};

struct Reader {
  const std::string& in;
  std::size_t at = 0;
  template <class T>
  T get() {
    if (at + sizeof(T) > in.size()) throw bad_input("batch: a rank's pair results are damaged (truncated)");
    T v;
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string get_text() {
    const auto n = get<std::uint64_t>();
    if (n > in.size() - at) throw bad_input("batch: a rank's pair results are damaged (text length)");
    std::string s = in.substr(at, n);
    at += n;
    return s;
  }
};

}  // namespace

Ranks::Ranks() {
#if VANTAGE_WITH_MPI
  if (!launched_by_mpirun()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  std::atexit(finalize);
  if (provided < MPI_THREAD_SERIALIZED)
    throw runtime_failure("MPI offers no MPI_THREAD_SERIALIZED: the batch's jobs call it from worker threads");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
#endif
}

Ranks& Ranks::world() {
  static Ranks ranks;
  return ranks;
}

std::vector<std::string> Ranks::all_gather(const std::string& mine) const {
  if (size_ == 1) return {mine};
#if VANTAGE_WITH_MPI
  const long long n = static_cast<long long>(mine.size());
  if (n > INT32_MAX) throw runtime_failure("batch: a rank's message exceeds 2 GB");
  int count = static_cast<int>(n);
  std::vector<int> counts(size_), offsets(size_);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  long long total = 0;
  for (int r = 0; r < size_; ++r) {
    offsets[r] = static_cast<int>(total);
    total += counts[r];
  }
  if (total > INT32_MAX) throw runtime_failure("batch: the gathered results exceed 2 GB");
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(mine.data(), count, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (int r = 0; r < size_; ++r) out.push_back(all.substr(offsets[r], counts[r]));
  return out;
#else
  return {mine};
#endif
}

std::string held(const std::exception& e) {
  const auto* v = dynamic_cast<const Error*>(&e);
  return std::string(v && v->kind() == ErrorKind::BadInput ? "B" : "R") + e.what();
}

void Ranks::agree(const std::string& step, const std::string& error) const {
  const auto said = all_gather(error);
  for (std::size_t r = 0; r < said.size(); ++r) {
    if (said[r].empty()) continue;
    const std::string what = "batch: rank " + std::to_string(r) + " of " + std::to_string(said.size()) +
                             " failed in '" + step + "': " + said[r].substr(1);
    if (said[r][0] == 'B') throw bad_input(what);
    throw runtime_failure(what);
  }
}

std::vector<std::vector<std::size_t>> assign_pairs(const std::vector<registration::ScanPair>& pairs,
                                                   const std::vector<std::uint64_t>& points, int ranks) {
  // Pairs in the order of their scans, cut into `ranks` runs of about equal cost: a run's
  // pairs share most of their scans, so each rank prepares few scans beyond its own.
  std::vector<std::size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return pairs[a] < pairs[b]; });
  auto cost = [&](std::size_t k) { return points[pairs[k].first] + points[pairs[k].second]; };
  std::uint64_t total = 0;
  for (std::size_t k : order) total += cost(k);
  std::vector<std::vector<std::size_t>> out(static_cast<std::size_t>(ranks));
  std::uint64_t done = 0;
  for (std::size_t k : order) {
    // The run whose share of the total this pair's middle falls in.
    const long double middle = static_cast<long double>(done) + cost(k) / 2.0L;
    const auto r = std::min<std::size_t>(static_cast<std::size_t>(middle * ranks / std::max<std::uint64_t>(1, total)),
                                         static_cast<std::size_t>(ranks - 1));
    out[r].push_back(k);
    done += cost(k);
  }
  for (auto& v : out) std::sort(v.begin(), v.end());
  return out;
}

std::string encode_pairs(const std::vector<std::size_t>& which, const std::vector<registration::PairResult>& results) {
  Writer w;
  w.put<std::uint64_t>(which.size());
  for (std::size_t k : which) {
    const auto& p = results[k];
    const auto& r = p.icp;
    w.put<std::uint64_t>(k);
    w.put<std::uint64_t>(p.target);
    w.put<std::uint64_t>(p.source);
    w.put<std::uint64_t>(p.submap_scans);
    w.put<std::int32_t>(static_cast<std::int32_t>(r.status));
    w.put<std::uint8_t>(r.converged);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) w.put<double>(r.T_target_source.matrix()(i, j));
    w.put<std::int32_t>(r.iterations);
    w.put<std::uint64_t>(r.source_points);
    w.put<std::uint64_t>(r.target_points);
    w.put<std::uint64_t>(r.inliers);
    w.put<double>(r.inlier_fraction);
    w.put<double>(r.rmse);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) w.put<double>(r.information(i, j));
    w.put<double>(r.time_s);
    w.put_text(r.message);
  }
  return w.out;
}

void decode_pairs(const std::string& bytes, std::vector<registration::PairResult>& results) {
  Reader rd{bytes};
  const auto n = rd.get<std::uint64_t>();
  for (std::uint64_t c = 0; c < n; ++c) {
    const auto k = rd.get<std::uint64_t>();
    if (k >= results.size()) throw bad_input("batch: a rank's pair results name a pair that does not exist");
    auto& p = results[k];
    auto& r = p.icp;
    p.target = rd.get<std::uint64_t>();
    p.source = rd.get<std::uint64_t>();
    p.submap_scans = rd.get<std::uint64_t>();
    r.status = static_cast<registration::IcpStatus>(rd.get<std::int32_t>());
    r.converged = rd.get<std::uint8_t>() != 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) r.T_target_source.matrix()(i, j) = rd.get<double>();
    r.iterations = rd.get<std::int32_t>();
    r.source_points = rd.get<std::uint64_t>();
    r.target_points = rd.get<std::uint64_t>();
    r.inliers = rd.get<std::uint64_t>();
    r.inlier_fraction = rd.get<double>();
    r.rmse = rd.get<double>();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) r.information(i, j) = rd.get<double>();
    r.time_s = rd.get<double>();
    r.message = rd.get_text();
  }
  if (rd.at != bytes.size()) throw bad_input("batch: a rank's pair results are damaged (trailing bytes)");
}

}  // namespace vantage::jobs::batch
