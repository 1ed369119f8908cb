// The authoring tool's page and its files, compiled into mib (cmake/embed_file.cmake) so that
// `mib serve` needs no files beside it: web/authoring/*, and the three.js bundle and the shared
// skeleton drawing (mib/offline/web_assets.h).
#ifndef MIB_SRC_SERVER_APP_FILES_H_
#define MIB_SRC_SERVER_APP_FILES_H_

#include <optional>
#include <string_view>

namespace mib {

struct AppFile {
  std::string_view content_type;
  std::string_view body;
};

// The file served at `path` ("/" is the page), or nothing.
std::optional<AppFile> app_file(std::string_view path);

}  // namespace mib

#endif  // MIB_SRC_SERVER_APP_FILES_H_
