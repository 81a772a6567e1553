#pragma once
// Errors: what went wrong and where (a file, an accessor, a line of a script). Public functions that
// can fail on user input return Result<T>; nothing in persona aborts or throws into a host.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace persona {

enum class ErrorCode {
  invalid_argument,  // a caller's mistake (bad option, out-of-range value)
  io,                // a file could not be opened, read or written
  invalid_data,      // the input is malformed (glTF, WAV, JSON, transcript ...)
  unsupported,       // valid input that persona does not handle
  device,            // a device: Vulkan (none, an API call failed, device lost) or a camera
  not_found,         // a named thing is absent (a model file, a target name)
  internal,          // a bug in persona
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;  // what went wrong, in words a user can act on
  std::string where;    // the file, object or position it concerns; may be empty

  // "where: message" (or just the message).
  std::string describe() const;
};

// Internal code may throw this; API boundaries convert it to Result with capture().
class Exception : public std::runtime_error {
 public:
  explicit Exception(Error e) : std::runtime_error(e.describe()), error_(std::move(e)) {}
  const Error& error() const { return error_; }
 private:
  Error error_;
};

[[noreturn]] void fail(ErrorCode code, std::string message, std::string where = {});

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(Error error) : v_(std::move(error)) {}
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return check(), std::get<0>(v_); }
  const T& value() const& { return check(), std::get<0>(v_); }
  T&& value() && { return check(), std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const Error& error() const { return std::get<1>(v_); }
 private:
  void check() const {
    if (!ok()) throw Exception(std::get<1>(v_));
  }
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : e_(std::move(error)) {}
  bool ok() const { return !e_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *e_; }
 private:
  std::optional<Error> e_;
};

// Runs `f`, turning persona::Exception (and any std::exception, as ErrorCode::internal) into an Error.
template <class F>
auto capture(F&& f) -> Result<decltype(f())> {
  try {
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      return {};
    } else {
      return f();
    }
  } catch (const Exception& e) {
    return e.error();
  } catch (const std::bad_alloc&) {
    return Error{ErrorCode::internal, "out of memory", {}};
  } catch (const std::exception& e) {
    return Error{ErrorCode::internal, e.what(), {}};
  }
}

}  // namespace persona
