// Escaping text for XML and SVG documents (the reports' and phase plots' SVG writers).
#ifndef MIB_OFFLINE_XML_ESCAPE_H_
#define MIB_OFFLINE_XML_ESCAPE_H_

#include <string>

namespace mib {

// `text` with &, <, > and " replaced by their entities, safe in element text and attribute values.
std::string xml_escape(const std::string& text);

}  // namespace mib

#endif  // MIB_OFFLINE_XML_ESCAPE_H_
