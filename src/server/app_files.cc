#include "app_files.h"

#include "mib/offline/web_assets.h"

// Defined by the sources that src/CMakeLists.txt embeds from web/authoring/.
namespace mib::embedded {
std::string_view authoring_index_html();
std::string_view authoring_app_css();
std::string_view authoring_api_js();
std::string_view authoring_app_js();
std::string_view authoring_clip_browser_js();
std::string_view authoring_composition_js();
std::string_view authoring_ground_js();
std::string_view authoring_key_panel_js();
std::string_view authoring_stage_js();
std::string_view authoring_timeline_js();
}  // namespace mib::embedded

namespace mib {

std::optional<AppFile> app_file(std::string_view path) {
  constexpr std::string_view kHtml = "text/html; charset=utf-8";
  constexpr std::string_view kCss = "text/css; charset=utf-8";
  constexpr std::string_view kJs = "text/javascript; charset=utf-8";
  struct Entry {
    std::string_view path;
    std::string_view content_type;
    std::string_view (*body)();
  };
  static constexpr Entry kFiles[] = {
      {"/", kHtml, embedded::authoring_index_html},
      {"/index.html", kHtml, embedded::authoring_index_html},
      {"/app.css", kCss, embedded::authoring_app_css},
      {"/api.js", kJs, embedded::authoring_api_js},
      {"/app.js", kJs, embedded::authoring_app_js},
      {"/clip_browser.js", kJs, embedded::authoring_clip_browser_js},
      {"/composition.js", kJs, embedded::authoring_composition_js},
      {"/ground.js", kJs, embedded::authoring_ground_js},
      {"/key_panel.js", kJs, embedded::authoring_key_panel_js},
      {"/stage.js", kJs, embedded::authoring_stage_js},
      {"/timeline.js", kJs, embedded::authoring_timeline_js},
      {"/three.js", kJs, three_js_bundle},
      {"/motion_view.js", kJs, motion_view_js},
  };
  for (const Entry& entry : kFiles) {
    if (entry.path == path) return AppFile{entry.content_type, entry.body()};
  }
  return std::nullopt;
}

}  // namespace mib
