#pragma once
// The processes of `mpirun -np N vantage batch` (issue 16): MPI when the build has it and
// the process was started by mpirun (or another launcher that sets the PMI environment),
// else one rank. Only the batch pipeline talks to other ranks, and only through this.
// Every call is collective: each rank calls it in the same order. Calls come from one
// thread at a time (MPI_THREAD_SERIALIZED), which the batch's job graph guarantees: its
// distributed steps depend on each other.
#include <string>
#include <vector>

#include "vantage/registration/batch.hpp"

namespace vantage::jobs::batch {

class Ranks {
 public:
  /// The world: MPI initialised on first use (and finalised at exit) when launched by
  /// mpirun. Call it first from the main thread.
  static Ranks& world();
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  bool distributed() const { return size_ > 1; }
  /// Every rank's `mine`, in rank order, on every rank.
  std::vector<std::string> all_gather(const std::string& mine) const;
  /// The end of a distributed step: `error` is this rank's failure as held() made it (""
  /// when it did its part). When any rank failed, every rank throws the same Error, of the
  /// first failed rank's kind (BadInput or Runtime), naming that rank, the step and what
  /// it said.
  void agree(const std::string& step, const std::string& error) const;

 private:
  Ranks();
  int rank_ = 0, size_ = 1;
};

/// A failure kept for Ranks::agree: its kind and message.
std::string held(const std::exception& e);

/// The pairs each rank registers: the pairs in the order of their scans, cut into runs of
/// about equal cost (the two scans' points), one run per rank. A survey's and a tour's scans
/// are stored in an order that follows space, so a run's pairs share most of their scans
/// and each rank prepares few beyond its own. Deterministic.
std::vector<std::vector<std::size_t>> assign_pairs(const std::vector<registration::ScanPair>& pairs,
                                                   const std::vector<std::uint64_t>& points, int ranks);

/// A pair's ICP result as bytes and back, exactly (every double by its bits).
std::string encode_pairs(const std::vector<std::size_t>& which, const std::vector<registration::PairResult>& results);
/// Fills `results[k]` for each pair k the bytes hold; BadInput when they are damaged.
void decode_pairs(const std::string& bytes, std::vector<registration::PairResult>& results);

}  // namespace vantage::jobs::batch
