// Mirroring a clip across the character's sagittal plane, with left/right joint pairing.
//
// Mirroring reflects the world across a vertical plane (its normal is a world axis, X by default)
// and swaps each left joint with its right partner. Global positions are mirrored exactly:
//   p'_j = S p_{m(j)},  S = diag(-1, 1, 1) for the X axis,
// and rotations are conjugated by S. A constant per-joint rest correction makes the result
// consistent with the unchanged skeleton offsets even when a rig's bone axes are not themselves
// symmetric, so the mirrored clip plays on the same skeleton. Mirroring twice gives the original
// clip back (up to rounding).
#ifndef MIB_CORE_MIRROR_H_
#define MIB_CORE_MIRROR_H_

#include <string>
#include <utility>
#include <vector>

#include "mib/core/clip.h"

namespace mib {

// For every joint, the index of its mirror partner (itself for centre joints).
using MirrorMap = std::vector<int>;

// Pairs joints by name. Recognised conventions (case-insensitive where it cannot be ambiguous):
// "Left*"/"Right*" anywhere in the name (LeftUpLeg, Bip01_Left_Foot), "*_L"/"*_R" and "*.L"/"*.R"
// suffixes, "L_*"/"R_*" prefixes, and a lower-case "l"/"r" prefix before an upper-case letter
// (lShldr/rShldr). A name only pairs if its partner exists.
MirrorMap mirror_map_from_names(const Skeleton& skeleton);

// A map from explicit name pairs (a profile's override); joints not named map to themselves.
// Returns false and sets *error if a name is unknown or a joint is paired twice.
bool mirror_map_from_pairs(const Skeleton& skeleton,
                           const std::vector<std::pair<std::string, std::string>>& pairs,
                           MirrorMap* out, std::string* error);

// The pairs of a map as (left-or-first, right-or-second) names, each pair once.
std::vector<std::pair<std::string, std::string>> mirror_pairs(const Skeleton& skeleton,
                                                              const MirrorMap& map);

// Mirrors the clip across the plane whose normal is world axis `axis` (0 = X, 1 = Y, 2 = Z).
// `map` must be an involution of the joints (map[map[j]] == j).
Clip mirror_clip(const Clip& clip, const MirrorMap& map, int axis = 0);

}  // namespace mib

#endif  // MIB_CORE_MIRROR_H_
