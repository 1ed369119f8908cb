#include "json_syntax_error.h"

#include <algorithm>

namespace mib {

// nlohmann reports a byte count; people and editors want line and column (both from 1).
ParseError json_syntax_error(const std::string& text, const std::string& source,
                             const nlohmann::json::parse_error& e) {
  const size_t at = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
  int line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  const int column = static_cast<int>(at - line_start) + 1;
  // what() reads "[json.exception.parse_error.101] parse error at line 1, column 2: MESSAGE";
  // keep MESSAGE, since the position is reported our way.
  std::string message = e.what();
  const size_t column_at = message.find(", column ");
  const size_t colon =
      column_at == std::string::npos ? message.find("] ") : message.find(": ", column_at);
  if (colon != std::string::npos) message = message.substr(colon + 2);
  return ParseError(source, line, column, "invalid JSON: " + message);
}

}  // namespace mib
