// Internal to mib_offline: JSON syntax errors reported as "FILE:LINE:COLUMN: invalid JSON: ...".
#ifndef MIB_SRC_OFFLINE_JSON_SYNTAX_ERROR_H_
#define MIB_SRC_OFFLINE_JSON_SYNTAX_ERROR_H_

#include <nlohmann/json.hpp>
#include <string>

#include "mib/offline/error.h"

namespace mib {

ParseError json_syntax_error(const std::string& text, const std::string& source,
                             const nlohmann::json::parse_error& e);

}  // namespace mib

#endif  // MIB_SRC_OFFLINE_JSON_SYNTAX_ERROR_H_
