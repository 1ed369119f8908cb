// Errors raised by mib's file readers and writers.
//
// Offline code (file formats, dataset tools) reports bad input by throwing mib::Error, whose
// message names the file and what was wrong; ParseError adds the line and column. The command-line
// tool catches them and exits with status 1. The runtime library never throws.
#ifndef MIB_OFFLINE_ERROR_H_
#define MIB_OFFLINE_ERROR_H_

#include <stdexcept>
#include <string>

namespace mib {

// A user-facing error: bad input, a missing file, an impossible request.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A syntax or content error at a position in a text file. what() reads
// "FILE:LINE:COLUMN: MESSAGE", lines and columns counted from 1.
class ParseError : public Error {
 public:
  ParseError(std::string file, int line, int column, std::string message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string message_;
};

}  // namespace mib

#endif  // MIB_OFFLINE_ERROR_H_
