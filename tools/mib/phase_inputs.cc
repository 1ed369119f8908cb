#include "phase_inputs.h"

#include <fmt/core.h>

#include "mib/offline/dataset_split.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"

namespace mib::cli {
namespace {

SkeletonProfile checked(SkeletonProfile profile, const std::string& source, const Clip& clip,
                        const std::string& clip_path) {
  if (const std::string problem = validate_profile(profile, clip.skeleton); !problem.empty()) {
    throw Error(fmt::format("the profile {} does not fit {}: {}", source, clip_path, problem));
  }
  return profile;
}

SkeletonProfile derived_or_default(const Clip& clip) {
  try {
    return derive_profile(clip);
  } catch (const Error&) {
    // A profile file may define every field; if it does not, validation names what is missing.
    return SkeletonProfile{};
  }
}

}  // namespace

std::vector<std::string> phase_input_files(const std::vector<std::string>& data,
                                           const std::string& split) {
  DatasetSplit which;
  if (!parse_dataset_split(split, &which)) {
    throw Error("--split " + split + ": expected train, test or all");
  }
  std::vector<std::string> files;
  for (const std::string& argument : data) {
    const std::vector<std::string> found = find_motion_files({argument});
    if (found.empty()) throw Error(argument + ": no .bvh files found (searched recursively)");
    files.insert(files.end(), found.begin(), found.end());
  }
  // An argument named twice (or a file inside a folder also given) counts once.
  std::vector<std::string> unique = find_motion_files(files);
  std::vector<std::string> selected = select_split(unique, which);
  if (selected.empty()) {
    throw Error(fmt::format("none of the {} BVH files under --data is in the {} split",
                            unique.size(), split));
  }
  return selected;
}

SkeletonProfile read_profile_for(const std::string& path, const Clip& clip,
                                 const std::string& clip_path) {
  return checked(read_profile(path, derived_or_default(clip)), path, clip, clip_path);
}

SkeletonProfile parse_profile_for(const std::string& json, const std::string& source,
                                  const Clip& clip, const std::string& clip_path) {
  return checked(parse_profile(json, source, derived_or_default(clip)), source, clip, clip_path);
}

}  // namespace mib::cli
