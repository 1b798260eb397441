// Result<T>: the return type of operations that can fail on a user's input
// (a file, an option), in the spirit of vk-bootstrap's Result and
// std::expected. Programming errors use CHECK (Check.hpp) instead.
#pragma once

#include <string>
#include <utility>
#include <variant>

#include "scene/Check.hpp"

namespace thinvol {

enum class ErrorCode {
  BadInput,     // the user's file or option is wrong (exit code 2)
  Io,           // a file could not be read or written (exit code 2)
  Unsupported,  // valid but not handled, e.g. a vector-valued volume (exit code 2)
  Internal,     // a bug or an environment failure (exit code 1)
};

struct Error {
  ErrorCode code = ErrorCode::BadInput;
  std::string where;  // usually a file path; may be empty
  std::string what;   // one line, lower case, no trailing period

  // "<where>: <what>", the text after "error: " on the command line: one
  // line, whatever a file name or a library's text held (a byte below a
  // space but the tab, and DEL, shown as \xNN).
  std::string message() const { return oneLine(where.empty() ? what : where + ": " + what); }

  static std::string oneLine(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
      const unsigned char u = static_cast<unsigned char>(c);
      if ((u >= 0x20 && u != 0x7f) || c == '\t') {
        out += c;
        continue;
      }
      static const char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
    return out;
  }
};

inline Error badInput(std::string where, std::string what) {
  return Error{ErrorCode::BadInput, std::move(where), std::move(what)};
}
inline Error ioError(std::string where, std::string what) {
  return Error{ErrorCode::Io, std::move(where), std::move(what)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(Error error) : v_(std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    CHECK_MSG(ok(), error().message());
    return std::get<0>(v_);
  }
  const T& value() const& {
    CHECK_MSG(ok(), error().message());
    return std::get<0>(v_);
  }
  T&& value() && {
    CHECK_MSG(ok(), error().message());
    return std::get<0>(std::move(v_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const {
    CHECK(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), failed_(true) {}

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    CHECK(failed_);
    return error_;
  }

 private:
  Error error_;
  bool failed_ = false;
};

// Propagate an error from a Result-returning expression.
#define TV_TRY(expr)                                         \
  do {                                                       \
    auto tv_try_result_ = (expr);                            \
    if (!tv_try_result_.ok()) return tv_try_result_.error(); \
  } while (false)

}  // namespace thinvol
