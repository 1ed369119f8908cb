// GLB (binary glTF 2.0) export of a clip: the skeleton as a node hierarchy with a skin, and the
// motion as one animation (translation and rotation channels per joint), so that results open in
// Blender, Unreal, Unity and three.js.
#ifndef MIB_OFFLINE_GLB_H_
#define MIB_OFFLINE_GLB_H_

#include <string>

#include "mib/core/clip.h"

namespace mib {

struct GlbWriteOptions {
  // Multiplies lengths on export; glTF is in metres, BVH usually in centimetres.
  double unit_scale = 0.01;
};

// The GLB file's bytes. `name` names the scene (its file stem) and starts error messages, e.g. the
// path it is for. Throws Error for a clip that cannot be written.
std::string format_glb(const Clip& clip, const std::string& name,
                       const GlbWriteOptions& options = {});

// Writes `clip` to `path` atomically (temporary file + rename). Throws Error on failure.
void write_glb(const Clip& clip, const std::string& path, const GlbWriteOptions& options = {});

}  // namespace mib

#endif  // MIB_OFFLINE_GLB_H_
