#include "mib/offline/error.h"

#include <string>
#include <utility>

namespace mib {

namespace {

std::string format_position(const std::string& file, int line, int column,
                            const std::string& message) {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
}

}  // namespace

ParseError::ParseError(std::string file, int line, int column, std::string message)
    : Error(format_position(file, line, column, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      message_(std::move(message)) {}

}  // namespace mib
