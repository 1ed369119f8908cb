// Reading, writing and deriving skeleton profiles (see mib/core/profile.h for the fields).
//
// JSON layout (every key optional in an override file; a full profile has them all):
//   {
//     "name": "lafan1", "root_bone": "Hips",
//     "facing": {"method": "hips_and_shoulders", "left_hip": "LeftUpLeg", "right_hip":
//     "RightUpLeg",
//                "left_shoulder": "LeftArm", "right_shoulder": "RightArm"},
//     "contacts": [{"bone": "LeftFoot", "end_site": false, "height": 0.15, "velocity": 1.0}, ...],
//     "mirror_pairs": [["LeftUpLeg", "RightUpLeg"], ...], "mirror_axis": "x",
//     "unit_scale": 0.01, "frame_rate": 30
//   }
#ifndef MIB_OFFLINE_PROFILE_IO_H_
#define MIB_OFFLINE_PROFILE_IO_H_

#include <string>

#include "mib/core/profile.h"
#include "mib/core/skeleton.h"

namespace mib {

struct Clip;

// Parses a profile from JSON text; throws ParseError/Error naming `source_name`, the key and what
// was expected. Keys absent from the text keep their values from `base`, so an override file can
// change a single field of a derived profile.
SkeletonProfile parse_profile(const std::string& text, const std::string& source_name,
                              const SkeletonProfile& base = {});
SkeletonProfile read_profile(const std::string& path, const SkeletonProfile& base = {});

std::string format_profile(const SkeletonProfile& profile);                   // pretty JSON
void write_profile(const SkeletonProfile& profile, const std::string& path);  // atomic

// Derives a profile from a clip's skeleton by names and topology (hips, facing bones, feet/hands/
// paws, mirror pairs) and its data (unit from the body height, frame rate from the clip).
SkeletonProfile derive_profile(const Clip& clip);

// Checks that every bone the profile names exists in the skeleton and the values are in range.
// Empty string if valid, else a message naming the field and the bone.
std::string validate_profile(const SkeletonProfile& profile, const Skeleton& skeleton);

}  // namespace mib

#endif  // MIB_OFFLINE_PROFILE_IO_H_
