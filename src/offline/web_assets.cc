#include "mib/offline/web_assets.h"

#include "embedded_files.h"

namespace mib {

std::string_view three_js_bundle() { return embedded::three_js(); }
std::string_view motion_view_js() { return embedded::motion_view_js(); }

}  // namespace mib
