// Files embedded into mib_offline at build time (cmake/embed_file.cmake): the HTML player's page
// template, style and scripts, and the three.js bundle it inlines. The bundle and motion_view.js
// are also what the authoring tool serves (mib/offline/web_assets.h).
#ifndef MIB_SRC_OFFLINE_EMBEDDED_FILES_H_
#define MIB_SRC_OFFLINE_EMBEDDED_FILES_H_

#include <string_view>

namespace mib::embedded {

std::string_view player_html();     // web/player/player.html
std::string_view player_css();      // web/player/player.css
std::string_view player_js();       // web/player/player.js
std::string_view motion_view_js();  // web/player/motion_view.js (shared with the authoring tool)
std::string_view three_js();        // third_party/three/three.player.min.js

}  // namespace mib::embedded

#endif  // MIB_SRC_OFFLINE_EMBEDDED_FILES_H_
