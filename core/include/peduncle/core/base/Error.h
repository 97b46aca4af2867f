#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace peduncle::core {

/// What kind of failure an Error is, for control flow (never compare messages).
enum class ErrorKind {
  Io,           ///< a file or folder could not be opened, read, written or renamed
  Format,       ///< a file's contents are damaged or not what its format says
  Invalid,      ///< a value (option, parameter, manifest entry) is out of range or inconsistent
  Unsupported,  ///< valid, but something this build or format cannot do
  Cancelled,    ///< the user (or a newer request) cancelled the work
  Internal,     ///< a library failed in a way the input does not explain
};
/// "io", "format", "invalid", "unsupported", "cancelled", "internal".
const char* errorKindName(ErrorKind kind);

/// Something the user can do about an error that a front end says in its own words (the CLI
/// names its command and flag). The reason already says it in plain words.
enum class ErrorRemedy {
  None,
  RemapLabels,  ///< the file's label ids are foreign: map them onto the schema's
};

/// An error meant for a person: the file it concerns (may be empty), the reason, and its kind.
/// Reasons say what is wrong with the value, never which command-line flag carried it; the CLI
/// adds flag names where it passes values on.
struct Error {
  std::string file;
  std::string reason;
  ErrorKind kind = ErrorKind::Invalid;
  ErrorRemedy remedy = ErrorRemedy::None;

  Error() = default;
  /// Every error states its kind; there is no default, so a new site has to choose one.
  Error(std::string inFile, std::string inReason, ErrorKind inKind)
      : file(std::move(inFile)), reason(std::move(inReason)), kind(inKind) {}
  /// The error cancelled work returns (reason "cancelled").
  static Error cancelled(std::string file = {}) {
    return Error(std::move(file), "cancelled", ErrorKind::Cancelled);
  }
  bool isCancelled() const { return kind == ErrorKind::Cancelled; }
  /// The same error (kind and remedy kept) about `newFile` with `newReason`, for wrapping.
  Error rephrased(std::string newFile, std::string newReason) const {
    Error e(std::move(newFile), std::move(newReason), kind);
    e.remedy = remedy;
    return e;
  }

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
