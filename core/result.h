#pragma once
// Result<T> / Error: expected failures as values, shaped like std::expected (C++23), for C++20.

#include <cerrno>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace station {

// What kind of failure; callers branch on this, people read the message.
enum class ErrorCode {
  kInvalidArgument,     // a value given by the caller or a config is out of range or malformed
  kNotFound,            // a file, key, device or item does not exist
  kIo,                  // a system call failed (errno attached)
  kParse,               // a file's content is malformed (message names file and line/offset)
  kUnsupported,         // a valid request this build or device cannot do
  kTimeout,             // nothing arrived in time
  kDisconnected,        // a device went away
  kEndOfStream,         // a finite source has no more data
  kCancelled,           // stopped on request
  kFailedPrecondition,  // called in the wrong state
  kInternal,            // a bug or an unexpected third-party failure
};

// Short stable name of a code ("parse", "io", ...), for logs and JSON.
const char* errorCodeName(ErrorCode code);

// An error: code, a message that says what and where (and what to do), errno when a system call failed.
class Error {
 public:
  Error(ErrorCode code, std::string message, int sysErrno = 0)
      : code_(code), message_(std::move(message)), sysErrno_(sysErrno) {}

  // An error for a failed system call; reads errno now unless given.
  static Error fromErrno(std::string message, int sysErrno = errno) {
    return Error(ErrorCode::kIo, std::move(message), sysErrno);
  }

  ErrorCode code() const { return code_; }
  const std::string& message() const { return message_; }
  int sysErrno() const { return sysErrno_; }
  // The message, followed by ": <strerror>" when errno is set.
  std::string toString() const;
  // A copy with "context: " put in front of the message (keeps code and errno).
  Error withContext(const std::string& context) const;

 private:
  ErrorCode code_;
  std::string message_;
  int sysErrno_;
};

// Either a T or an Error. Construct from a T or from an Error.
template <class T>
class [[nodiscard]] Result {
 public:
  using value_type = T;
  Result(const T& value) : state_(std::in_place_index<0>, value) {}
  Result(T&& value) : state_(std::in_place_index<0>, std::move(value)) {}
  Result(Error error) : state_(std::in_place_index<1>, std::move(error)) {}
  template <class U>
  requires(std::is_constructible_v<T, U&&> && !std::is_same_v<std::remove_cvref_t<U>, T> &&
           !std::is_same_v<std::remove_cvref_t<U>, Error> &&
           !std::is_same_v<std::remove_cvref_t<U>, Result<T>>) Result(U&& value)
      : state_(std::in_place_index<0>, T(std::forward<U>(value))) {}

  bool has_value() const { return state_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { return std::get<1>(state_); }

  template <class U>
  T value_or(U&& fallback) const& {
    return has_value() ? value() : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  std::variant<T, Error> state_;
};

// Result<void>: success or an Error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}
  bool has_value() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_{ErrorCode::kInternal, ""};
  bool ok_ = true;
};

using Status = Result<void>;

// Success for Result<void>.
inline Status ok() {
  return {};
}

}  // namespace station

// Evaluates a Result expression; returns its Error from the enclosing function on failure.
#define STATION_TRY(expr)                                         \
  do {                                                            \
    auto&& station_try_result_ = (expr);                          \
    if (!station_try_result_) return station_try_result_.error(); \
  } while (0)

// Declares `var` from a Result expression's value, or returns its Error.
#define STATION_ASSIGN_OR_RETURN(var, expr)                                                         \
  auto STATION_CONCAT_(station_r_, __LINE__) = (expr);                                              \
  if (!STATION_CONCAT_(station_r_, __LINE__)) return STATION_CONCAT_(station_r_, __LINE__).error(); \
  var = std::move(*STATION_CONCAT_(station_r_, __LINE__))
#define STATION_CONCAT_INNER_(a, b) a##b
#define STATION_CONCAT_(a, b) STATION_CONCAT_INNER_(a, b)
