// Errors as values at module edges. The codes and their meaning follow gRPC/Abseil, numerically
// equal, so the server maps them one to one.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace pcm {

enum class StatusCode : int {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,  // the caller's input is wrong, whatever the system state
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,  // a limit was reached: points per job, memory, disk full
  kFailedPrecondition = 9,
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,  // a broken invariant of ours
  kUnavailable = 14,
  kDataLoss = 15,
};

// Name of a code, e.g. "INVALID_ARGUMENT".
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "INVALID_ARGUMENT: message", or "OK".
  std::string ToString() const;

  // Returns a copy whose message is `context + ": " + message()`; OK stays OK. A message that
  // already starts with the context and a colon (a reader's "path:line: ..." or "path: byte
  // N: ...", given the path) is kept as it is, so a file is named once however many layers add
  // it.
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgumentError(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFoundError(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status ResourceExhaustedError(std::string m) {
  return {StatusCode::kResourceExhausted, std::move(m)};
}
inline Status FailedPreconditionError(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status CancelledError(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
inline Status InternalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
inline Status DataLossError(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
inline Status OutOfRangeError(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
inline Status UnavailableError(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
// The code for a failed system call's errno, chosen as Abseil's ErrnoToStatusCode does.
StatusCode StatusCodeForErrno(int error_number);
inline Status PermissionDeniedError(std::string m) {
  return {StatusCode::kPermissionDenied, std::move(m)};
}

// A value or the Status that explains why there is none. REQUIRES for value(): ok().
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}        // NOLINT: implicit, like absl::StatusOr
  Result(Status status) : state_(std::move(status)) {  // NOLINT
    assert(!std::get<Status>(state_).ok() && "a Result needs a value or an error");
  }

  bool ok() const { return std::holds_alternative<T>(state_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(state_);
  }
  T& value() & { return std::get<T>(state_); }
  const T& value() const& { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<Status, T> state_;
};

}  // namespace pcm

// Returns from the enclosing function when `expr` (a Status) is not OK.
#define PCM_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::pcm::Status pcm_status_ = (expr);        \
    if (!pcm_status_.ok()) return pcm_status_; \
  } while (false)

#define PCM_CONCAT_INNER_(a, b) a##b
#define PCM_CONCAT_(a, b) PCM_CONCAT_INNER_(a, b)
// `PCM_ASSIGN_OR_RETURN(auto x, MakeX());` declares x from a Result or returns its Status.
#define PCM_ASSIGN_OR_RETURN(lhs, expr) \
  PCM_ASSIGN_OR_RETURN_IMPL_(PCM_CONCAT_(pcm_result_, __LINE__), lhs, expr)
#define PCM_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return tmp.status();              \
  lhs = std::move(tmp).value()
