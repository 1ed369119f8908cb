// Import of FBX and glTF/GLB files through assimp: the first skeleton and its first animation
// become a Clip, sampled at the animation's own rate (or `fps`).
#ifndef MIB_OFFLINE_SCENE_IMPORT_H_
#define MIB_OFFLINE_SCENE_IMPORT_H_

#include <string>

#include "mib/core/clip.h"

namespace mib {

struct SceneImportOptions {
  // Sampling rate; 0 = the spacing of the animation's keys when they are evenly spaced, else the
  // file's own rate, else 30.
  double fps = 0.0;
};

// Throws Error naming the file when it cannot be read or holds no skeleton/animation.
Clip import_scene(const std::string& path, const SceneImportOptions& options = {});

}  // namespace mib

#endif  // MIB_OFFLINE_SCENE_IMPORT_H_
