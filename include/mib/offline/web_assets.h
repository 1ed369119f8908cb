// The web files compiled into mib that more than one page uses: the three.js bundle
// (third_party/three) and the skeleton drawing shared by the HTML player and the authoring tool
// (web/player/motion_view.js). The HTML player inlines them; `mib serve` serves them.
#ifndef MIB_OFFLINE_WEB_ASSETS_H_
#define MIB_OFFLINE_WEB_ASSETS_H_

#include <string_view>

namespace mib {

std::string_view three_js_bundle();  // a classic script defining the global THREE
std::string_view motion_view_js();   // a classic script defining the global MibMotion

}  // namespace mib

#endif  // MIB_OFFLINE_WEB_ASSETS_H_
