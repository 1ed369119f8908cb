// A motion as a self-contained HTML page: a three.js view of the skeleton playing in a loop, with a
// timeline that marks the keyframes and shades the context frames, and translucent "ghosts" of the
// key poses. three.js and the player's own code (web/player/) are embedded into mib at build time
// and inlined into the page, so it opens offline from file:// with no files beside it.
//
// Units: world positions in metres (rounded to 1 mm in the page). The page holds its data as JSON
// in a <script type="application/json"> element; web/player/player.js documents the layout.
#ifndef MIB_OFFLINE_HTML_PLAYER_H_
#define MIB_OFFLINE_HTML_PLAYER_H_

#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/skeleton.h"

namespace mib {

struct HtmlAnimation {
  std::string title;  // shown in the page and its tab; empty: "mib motion"
  // Joint names and parents. End sites are drawn too when every frame has rotations; their offsets
  // must then be in metres like the frames.
  Skeleton skeleton;
  double fps = 30.0;  // playback rate, > 0
  // World joint positions in metres, one per skeleton joint; rotations are optional (empty, or one
  // per joint) and only place the end sites.
  std::vector<GlobalPose> frames;
  std::vector<int> key_frames;          // frame indices of the keyframes to highlight
  std::vector<std::string> key_labels;  // one per key (e.g. "key 2: run.bvh:30"), or none
  int context_frames = 0;               // leading frames that are context, drawn differently
};

// The whole page. Throws Error naming the problem for bad input: no frames, a frame whose joint
// count is not the skeleton's, non-finite values, a key frame or context length out of range.
std::string html_player_page(const HtmlAnimation& animation);

// The page's motion data alone, as JSON text (the layout web/player/motion_view.js reads, safe to
// inline in a <script> element): what the authoring tool's server sends its page. Throws Error like
// html_player_page().
std::string html_player_data_json(const HtmlAnimation& animation);

// Writes html_player_page(animation) to `path` atomically (temporary file + rename). Throws Error.
void write_html_player(const HtmlAnimation& animation, const std::string& path);

}  // namespace mib

#endif  // MIB_OFFLINE_HTML_PLAYER_H_
