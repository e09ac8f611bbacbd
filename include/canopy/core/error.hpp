#pragma once
/// @file Errors thrown by canopy. Every message names what was wrong (and, for files, the
/// file and the field) so that the command line can print it as it is.
#include <stdexcept>
#include <string>

namespace canopy {

/// Base of every canopy exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A caller passed a value outside the domain of a function (NaN, negative radius, ...).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A file or config could not be read: unreadable, malformed, inconsistent or incompatible.
/// The message has the form "<file>: <field>: <problem>".
class FormatError : public Error {
 public:
  FormatError(const std::string& file, const std::string& field, const std::string& problem)
      : Error(compose(file, field, problem)), file_(file), field_(field), problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  static std::string compose(const std::string& file, const std::string& field,
                             const std::string& problem) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (!field.empty()) s += ": " + field;
    return s + ": " + problem;
  }
  std::string file_, field_, problem_;
};

}  // namespace canopy
