// What the soak run's clients saw, call by call: counts by kind and outcome, and the unexpected
// outcomes themselves. Thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace pcm::soak {

enum class Outcome {
  kDone,              // a good job whose answer is the local run's
  kRefused,           // the server was full (RESOURCE_EXHAUSTED for --max-jobs)
  kFailedAsExpected,  // a hostile call that got the status it must get
  kUnexpected,        // a wrong status, or a good job whose answer differs
};

struct OutcomeCounts {
  uint64_t done = 0;
  uint64_t refused = 0;
  uint64_t failed_as_expected = 0;
  uint64_t unexpected = 0;

  uint64_t calls() const { return done + refused + failed_as_expected + unexpected; }
  void Add(const OutcomeCounts& other);
};

class Tally {
 public:
  // `kind` names the call (e.g. "good simplify", "stalled client"); `detail` says, for an
  // unexpected outcome, what came instead (the first kKeptDetails are kept).
  void Record(const std::string& kind, Outcome outcome, const std::string& detail = {});

  std::map<std::string, OutcomeCounts> ByKind() const;
  OutcomeCounts Total() const;
  std::vector<std::string> UnexpectedDetails() const;

  static constexpr size_t kKeptDetails = 20;

 private:
  mutable std::mutex mu_;
  std::map<std::string, OutcomeCounts> by_kind_;
  std::vector<std::string> details_;
};

// "1234 done, 5 refused, 300 failed as expected, 0 unexpected".
std::string Describe(const OutcomeCounts& counts);

}  // namespace pcm::soak
