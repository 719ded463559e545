#include "tests/soak/soak_tally.h"

#include <fmt/format.h>

namespace pcm::soak {

void OutcomeCounts::Add(const OutcomeCounts& other) {
  done += other.done;
  refused += other.refused;
  failed_as_expected += other.failed_as_expected;
  unexpected += other.unexpected;
}

void Tally::Record(const std::string& kind, Outcome outcome, const std::string& detail) {
  std::lock_guard lock(mu_);
  OutcomeCounts& counts = by_kind_[kind];
  switch (outcome) {
    case Outcome::kDone:
      ++counts.done;
      break;
    case Outcome::kRefused:
      ++counts.refused;
      break;
    case Outcome::kFailedAsExpected:
      ++counts.failed_as_expected;
      break;
    case Outcome::kUnexpected:
      ++counts.unexpected;
      if (details_.size() < kKeptDetails) details_.push_back(kind + ": " + detail);
      break;
  }
}

std::map<std::string, OutcomeCounts> Tally::ByKind() const {
  std::lock_guard lock(mu_);
  return by_kind_;
}

OutcomeCounts Tally::Total() const {
  std::lock_guard lock(mu_);
  OutcomeCounts total;
  for (const auto& [kind, counts] : by_kind_) total.Add(counts);
  return total;
}

std::vector<std::string> Tally::UnexpectedDetails() const {
  std::lock_guard lock(mu_);
  return details_;
}

std::string Describe(const OutcomeCounts& counts) {
  return fmt::format("{} done, {} refused, {} failed as expected, {} unexpected", counts.done,
                     counts.refused, counts.failed_as_expected, counts.unexpected);
}

}  // namespace pcm::soak
