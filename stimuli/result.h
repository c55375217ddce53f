#pragma once
// Errors are values at the boundaries: a parser returns Result<T>, which holds
// either the validated value or an InputError naming file, place and problem.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace plm {

// One line for the user: "<file>:<where>: <message>" (where may be empty).
struct InputError {
  std::string file;     // path as the user gave it
  std::string where;    // "line 12", "row 3", "key trials", ... or empty
  std::string message;  // what is wrong, lower case, no trailing period

  std::string to_string() const {
    std::string s = file;
    if (!where.empty()) s += (s.empty() ? "" : ":") + where;
    return s + (s.empty() ? "" : ": ") + message;
  }
};

template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(InputError error) : v_(std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return check(), std::get<0>(v_); }
  const T& value() const& { return check(), std::get<0>(v_); }
  T&& value() && { return check(), std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const InputError& error() const { return std::get<1>(v_); }

 private:
  void check() const {
    if (!ok()) throw std::logic_error("Result::value() on error: " + std::get<1>(v_).to_string());
  }
  std::variant<T, InputError> v_;
};

// For operations that produce nothing but can fail.
struct Ok {};
using Status = Result<Ok>;

}  // namespace plm
