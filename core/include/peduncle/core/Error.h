#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace peduncle::core {

/// An error meant for a person: the file it concerns (may be empty) and the reason.
struct Error {
  std::string file;
  std::string reason;

  /// "FILE: REASON", or just the reason when no file is involved.
  std::string message() const { return file.empty() ? reason : file + ": " + reason; }
};

/// Thrown by Result::value() when it holds an error; carries the Error.
class ErrorException : public std::runtime_error {
 public:
  explicit ErrorException(Error error)
      : std::runtime_error(error.message()), m_error(std::move(error)) {}
  const Error& error() const { return m_error; }

 private:
  Error m_error;
};

/// A value or an Error. Boundaries (I/O, model files, manifests) return these instead of
/// throwing, so callers decide how to show the message.
template <typename T>
class Result {
 public:
  Result(T value) : m_data(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : m_data(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(m_data); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    throwIfError();
    return std::get<T>(m_data);
  }
  T& value() & {
    throwIfError();
    return std::get<T>(m_data);
  }
  T&& value() && {
    throwIfError();
    return std::get<T>(std::move(m_data));
  }
  const Error& error() const { return std::get<Error>(m_data); }

 private:
  void throwIfError() const {
    if (!ok())
      throw ErrorException(std::get<Error>(m_data));
  }
  std::variant<T, Error> m_data;
};

/// Result of an operation that yields nothing but may fail.
class Status {
 public:
  Status() = default;
  Status(Error error) : m_error(std::move(error)) {}  // NOLINT: implicit by design
  bool ok() const { return !m_error.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *m_error; }

 private:
  std::optional<Error> m_error;
};

}  // namespace peduncle::core
