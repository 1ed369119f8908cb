// What `mib train-phases` and `mib phases` share: turning --data arguments and --split into BVH
// files, and resolving a skeleton profile against the data.
#ifndef MIB_TOOLS_MIB_PHASE_INPUTS_H_
#define MIB_TOOLS_MIB_PHASE_INPUTS_H_

#include <string>
#include <vector>

#include "mib/core/clip.h"
#include "mib/core/profile.h"

namespace mib::cli {

// The BVH files under the --data arguments (folders searched recursively, files taken as they are)
// that belong to `split` ("train", "test" or "all"). Throws mib::Error naming the argument for a
// missing path or a folder without BVH files, and when the split leaves no file.
std::vector<std::string> phase_input_files(const std::vector<std::string>& data,
                                           const std::string& split);

// The profile in `path` (JSON; fields it leaves out come from the profile derived from `clip`),
// checked against `clip`'s skeleton. Throws mib::Error saying what does not fit.
SkeletonProfile read_profile_for(const std::string& path, const Clip& clip,
                                 const std::string& clip_path);

// Checks a profile given as JSON text (e.g. recorded in a model) against `clip`'s skeleton.
SkeletonProfile parse_profile_for(const std::string& json, const std::string& source,
                                  const Clip& clip, const std::string& clip_path);

}  // namespace mib::cli

#endif  // MIB_TOOLS_MIB_PHASE_INPUTS_H_
