#pragma once
// Two-tier errors (STYLE.md habit 6): an expected failure -- a bad file, a missing frame -- is a
// returned value carrying a human-readable reason; a broken invariant is TENAX_CHECK'ed and aborts.

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace tenax {

// The reason an operation failed. `message` is complete on its own: it names the file, the line
// and the offending value where there is one ("rgb.txt:12: timestamp 3.2 is not after 3.4").
struct Error {
  std::string message;
};

// Either a value or an Error. Usage:
//   Result<Camera> cam = ReadCamera("camera.yaml");
//   if (!cam) return cam.error();
//   Use(*cam);
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Error error) : data_(std::move(error)) {}    // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<T>(data_); }
  T& value() & { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const { return std::get<Error>(data_); }

 private:
  std::variant<T, Error> data_;
};

// Success or an Error, for operations that return nothing.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  static Status Ok() { return {}; }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

}  // namespace tenax

// Aborts with a message when an invariant of the program (not of its input) does not hold.
#define TENAX_CHECK(cond, msg)                                                          \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", __FILE__, __LINE__, #cond, \
                   std::string(msg).c_str());                                           \
      std::abort();                                                                     \
    }                                                                                   \
  } while (false)
