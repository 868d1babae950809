// Errors raised at the library's boundaries.
//
// Everything the library throws derives from kcgmm::Error. Bad input (a file that
// is missing, malformed or out of bounds) is an InputError that names the file,
// the line where one is known, and what is wrong; the command line prints what()
// as one line and exits non-zero, the Python module raises ValueError/OSError.
// Bad options are an OptionError. Not converging is never an exception: it is an
// outcome in the report of the algorithm.
#pragma once

#include <stdexcept>
#include <string>

namespace kcgmm {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `file:line: reason` (line omitted when 0).
class InputError : public Error {
 public:
  InputError(std::string file, std::string reason, int line = 0)
      : Error(format(file, reason, line)), file_(std::move(file)), reason_(std::move(reason)), line_(line) {}
  const std::string& file() const { return file_; }
  const std::string& reason() const { return reason_; }
  int line() const { return line_; }

 private:
  static std::string format(const std::string& file, const std::string& reason, int line) {
    // Appends (not operator+) to dodge GCC 12's false -Wrestrict (PR 105329).
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) {
      s += ':';
      s += std::to_string(line);
    }
    s += ": ";
    s += reason;
    return s;
  }
  std::string file_, reason_;
  int line_;
};

// Bad options or arguments: an options struct failed validate(), or a call's
// arguments do not fit the model, clip or source (sizes, an index out of
// range); what() says which and why.
class OptionError : public Error {
 public:
  using Error::Error;
};

// The one validate() contract (STYLE.md): an options struct's validate()
// returns the reason it is invalid, naming the field, and "" when it is valid;
// where a call needs valid options it throws that reason as an OptionError.
inline void throw_if_invalid(const std::string& why) {
  if (!why.empty()) throw OptionError(why);
}

}  // namespace kcgmm
