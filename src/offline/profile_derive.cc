// Deriving a skeleton profile from a clip by joint names, topology and bone lengths.
//
// The steps, each with a name-based rule first and a topological or geometric fallback, so that an
// unfamiliar rig still gets a sensible profile:
//   1. Mirror pairs from the joint names (mirror_map_from_names).
//   2. The hips: the shallowest centre joint named like hips/pelvis, else the first joint with
//      three or more children (the legs and the spine branch there).
//   3. Limbs: a paired joint whose parent is a centre joint starts a limb; its chain follows the
//      child with the longest subtree (so twist bones and fingers do not end it). The two longest
//      pairs of limbs are the legs and the arms; the pair attached closer to the hips is the legs.
//   4. In each limb, the upper joint (hip, shoulder) and lower joint (ankle, wrist) by name, else
//   the
//      two consecutive longest segments (upper arm + forearm, thigh + shin), which skips clavicles
//      and toes.
//   5. Body plan from the skeleton alone: a quadruped's front limbs (upper -> lower joint) are
//   about
//      as long as its hind limbs (0.97 for the MANN dog), a person's arms about two thirds of the
//      legs (0.58 Bandai Namco, 0.68 LaFAN1), so a ratio >= 0.8 means quadruped. Pose cues (a
//      horizontal spine, four limbs on the ground) were tried and rejected: a clip of a sitting dog
//      has a steep spine throughout (3 of the 46 MANN clips read as bipeds), a crawling person a
//      horizontal one, and a profile must not change from clip to clip of the same rig.
//   6. Biped: facing from hips and shoulders, contacts hips, hands, feet (0.15 m, 1 m/s) as the
//      reference system. Quadruped: facing from neck - hips, contacts at the four limb tips
//      (end sites where present; 1/30 m, 1 m/s).
//   7. Unit from the body size (guess_length_unit), frame rate from the clip.
// What cannot be derived is collected and reported in one Error that says which field to override.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "mib/core/clip.h"
#include "mib/core/clip_ops.h"
#include "mib/core/mirror.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"

namespace mib {
namespace {

constexpr double kBipedContactHeight = 0.15;            // metres, as the reference's LaFAN1 sensors
constexpr double kQuadrupedContactHeight = 1.0 / 30.0;  // metres, as the reference's dog sensors
constexpr double kContactVelocity = 1.0;                // metres per second, both
constexpr double kQuadrupedLimbRatio = 0.8;             // front / hind limb length at or above this

// Lower-case letters and digits only, after any namespace ("mixamorig:LeftArm" -> "leftarm"), so
// that "Upper_Arm", "upperArm" and "UpperArm" compare alike.
std::string normalized(const std::string& name) {
  const size_t colon = name.rfind(':');
  std::string result;
  for (const char c : name.substr(colon == std::string::npos ? 0 : colon + 1)) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      result += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return result;
}

bool contains_any(const std::string& text, std::initializer_list<std::string_view> words) {
  return std::any_of(words.begin(), words.end(),
                     [&](std::string_view w) { return text.find(w) != std::string::npos; });
}

bool is_upper_leg_name(const std::string& n) {
  return contains_any(n, {"upleg", "upperleg", "thigh", "femur"});
}
bool is_upper_arm_name(const std::string& n) {
  if (contains_any(n, {"upperarm", "uparm", "shldr", "humerus"})) return true;
  return n.find("arm") != std::string::npos && !contains_any(n, {"forearm", "lowerarm", "lowarm"});
}
bool is_foot_name(const std::string& n) { return contains_any(n, {"foot", "ankle"}); }
bool is_hand_name(const std::string& n) { return contains_any(n, {"hand", "wrist"}); }

// Evidence that a chain is a leg (> 0) or an arm (< 0) from its names; used only to break ties.
int leg_evidence(const Skeleton& skeleton, const std::vector<int>& chain) {
  int score = 0;
  for (const int j : chain) {
    const std::string n = normalized(skeleton.joint(j).name);
    if (contains_any(n,
                     {"leg", "thigh", "foot", "knee", "ankle", "toe", "femur", "shin", "calf"})) {
      ++score;
    }
    if (contains_any(
            n, {"arm", "shoulder", "shldr", "clavicle", "collar", "hand", "elbow", "wrist"})) {
      --score;
    }
  }
  return score;
}

struct Limb {
  std::vector<int> chain;  // from the joint below the body to the tip
  int upper = -1;          // hip or shoulder joint (start of the two long segments)
  int lower = -1;          // ankle or wrist joint (end of the two long segments)
  double length = 0.0;     // upper -> lower along the chain, in file units
};

struct LimbPair {
  Limb left;
  Limb right;
  int attachment = -1;  // the centre joint both limbs hang from
};

// For every joint, the longest path down its subtree (to a leaf joint or its end site).
std::vector<double> subtree_extents(const Skeleton& skeleton) {
  std::vector<double> extent(skeleton.num_joints(), 0.0);
  for (int j = skeleton.num_joints() - 1; j >= 0; --j) {
    const Joint& joint = skeleton.joint(j);
    if (joint.end_site) extent[j] = std::max(extent[j], joint.end_site->norm());
    if (joint.parent >= 0) {
      extent[joint.parent] = std::max(extent[joint.parent], joint.offset.norm() + extent[j]);
    }
  }
  return extent;
}

std::vector<int> main_chain(const Skeleton& skeleton, const std::vector<double>& extent,
                            int start) {
  std::vector<int> chain = {start};
  for (;;) {
    const std::vector<int> children = skeleton.children(chain.back());
    if (children.empty()) break;
    int next = children.front();
    for (const int c : children) {
      if (skeleton.joint(c).offset.norm() + extent[c] >
          skeleton.joint(next).offset.norm() + extent[next]) {
        next = c;
      }
    }
    chain.push_back(next);
  }
  return chain;
}

// Finds the upper and lower joint: by name if both are recognised in order, else the pair of
// consecutive segments with the largest total length.
Limb make_limb(const Skeleton& skeleton, std::vector<int> chain, bool is_leg) {
  Limb limb;
  limb.chain = std::move(chain);
  const std::vector<int>& c = limb.chain;
  const int n = static_cast<int>(c.size());
  const auto segment = [&](int i) { return skeleton.joint(c[i + 1]).offset.norm(); };
  const auto length_between = [&](int a, int b) {
    double length = 0.0;
    for (int i = a; i < b; ++i) length += segment(i);
    return length;
  };
  int upper = -1;
  int lower = -1;
  for (int i = 0; i < n; ++i) {
    const std::string name = normalized(skeleton.joint(c[i]).name);
    if (upper < 0 && (is_leg ? is_upper_leg_name(name) : is_upper_arm_name(name))) upper = i;
    if (upper >= 0 && lower < 0 && i > upper &&
        (is_leg ? is_foot_name(name) : is_hand_name(name))) {
      lower = i;
    }
  }
  if (upper < 0 || lower < 0) {
    upper = 0;
    double best = -1.0;
    for (int i = 0; i + 2 < n; ++i) {
      const double two = segment(i) + segment(i + 1);
      if (two > best) {
        best = two;
        upper = i;
      }
    }
    lower = upper + 2;
  }
  limb.upper = c[upper];
  limb.lower = c[lower];
  limb.length = length_between(upper, lower);
  return limb;
}

bool is_centre(const MirrorMap& map, int j) { return map[j] == j; }

int depth(const Skeleton& skeleton, int j) {
  int d = 0;
  for (; skeleton.joint(j).parent >= 0; j = skeleton.joint(j).parent) ++d;
  return d;
}

// Number of edges between two joints in the tree.
int tree_distance(const Skeleton& skeleton, int a, int b) {
  int da = depth(skeleton, a);
  int db = depth(skeleton, b);
  int steps = 0;
  for (; da > db; --da, ++steps) a = skeleton.joint(a).parent;
  for (; db > da; --db, ++steps) b = skeleton.joint(b).parent;
  for (; a != b; steps += 2) {
    a = skeleton.joint(a).parent;
    b = skeleton.joint(b).parent;
  }
  return steps;
}

int find_hips(const Skeleton& skeleton, const MirrorMap& map) {
  int best = -1;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const std::string n = normalized(skeleton.joint(j).name);
    const bool named = contains_any(n, {"hips", "pelvis"}) || n == "hip";
    if (named && is_centre(map, j) && (best < 0 || depth(skeleton, j) < depth(skeleton, best))) {
      best = j;
    }
  }
  if (best >= 0) return best;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (skeleton.children(j).size() >= 3) return j;
  }
  return -1;
}

// The centre joint closest to the root whose name contains "neck", else the first centre child
// of the front-limb attachment that leads away from the hips, else the attachment itself.
int find_neck(const Skeleton& skeleton, const MirrorMap& map, int hips, int attachment) {
  int best = -1;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (is_centre(map, j) && normalized(skeleton.joint(j).name).find("neck") != std::string::npos &&
        (best < 0 || depth(skeleton, j) < depth(skeleton, best))) {
      best = j;
    }
  }
  if (best >= 0) return best;
  for (const int c : skeleton.children(attachment)) {
    if (is_centre(map, c) && c != hips) return c;
  }
  return attachment;
}

std::vector<LimbPair> find_limb_pairs(
    const Skeleton& skeleton, const MirrorMap& map,
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  const std::vector<double> extent = subtree_extents(skeleton);
  std::vector<LimbPair> result;
  for (const auto& [left_name, right_name] : pairs) {
    const int left = skeleton.find(left_name);
    const int right = skeleton.find(right_name);
    const int left_parent = skeleton.joint(left).parent;
    const int right_parent = skeleton.joint(right).parent;
    if (left_parent < 0 || right_parent < 0 || !is_centre(map, left_parent) ||
        left_parent != right_parent) {
      continue;
    }
    std::vector<int> left_chain = main_chain(skeleton, extent, left);
    std::vector<int> right_chain = main_chain(skeleton, extent, right);
    if (left_chain.size() < 3 || right_chain.size() < 3) continue;  // eyes, ears, small props
    LimbPair pair;
    pair.attachment = left_parent;
    pair.left.chain = std::move(left_chain);
    pair.right.chain = std::move(right_chain);
    result.push_back(std::move(pair));
  }
  // Longest first: legs and arms dominate any other paired branch (ears, wings of a costume).
  const auto reach = [&](const LimbPair& p) { return extent[p.left.chain.front()]; };
  std::stable_sort(result.begin(), result.end(),
                   [&](const LimbPair& a, const LimbPair& b) { return reach(a) > reach(b); });
  return result;
}

double unit_scale_for(const std::string& unit) {
  if (unit == "cm") return 0.01;
  if (unit == "m") return 1.0;
  if (unit == "mm") return 0.001;
  if (unit == "inch") return 0.0254;
  return 0.0;
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

}  // namespace

SkeletonProfile derive_profile(const Clip& clip) {
  const Skeleton& skeleton = clip.skeleton;
  const std::string invalid = clip.validate();
  if (!invalid.empty()) throw Error("cannot derive a skeleton profile: " + invalid);

  SkeletonProfile profile;
  std::vector<std::string> problems;  // each names the profile field(s) to set by hand
  const MirrorMap map = mirror_map_from_names(skeleton);
  profile.mirror_pairs = mirror_pairs(skeleton, map);

  const int hips = find_hips(skeleton, map);
  if (hips < 0) {
    problems.push_back(
        "no hips joint (no centre joint is named like hips or pelvis and none has three or more "
        "children): set \"root_bone\"");
  } else {
    profile.root_bone = skeleton.joint(hips).name;
  }

  std::vector<LimbPair> limbs = find_limb_pairs(skeleton, map, profile.mirror_pairs);
  if (limbs.size() < 2) {
    problems.push_back(
        "found " + std::to_string(limbs.size()) +
        " limb pair(s), need two (legs and arms); a limb pair is two chains of three or more "
        "joints hanging from one centre joint, paired by joint names (Left*/Right*, *_L/*_R, "
        "*.L/*.R, L_*/R_*, lName/rName; " +
        std::to_string(profile.mirror_pairs.size()) +
        " mirror pair(s) found): set \"facing\" and \"contacts\"");
  } else if (hips >= 0) {
    // Of the two longest pairs, the one hanging closer to the hips is the legs (hind limbs).
    LimbPair hind = limbs[0];
    LimbPair front = limbs[1];
    const int hind_distance = tree_distance(skeleton, hind.attachment, hips);
    const int front_distance = tree_distance(skeleton, front.attachment, hips);
    if (front_distance < hind_distance ||
        (front_distance == hind_distance &&
         leg_evidence(skeleton, front.left.chain) > leg_evidence(skeleton, hind.left.chain))) {
      std::swap(hind, front);
    }
    for (Limb* limb : {&hind.left, &hind.right}) *limb = make_limb(skeleton, limb->chain, true);
    for (Limb* limb : {&front.left, &front.right}) *limb = make_limb(skeleton, limb->chain, false);

    const double hind_length = hind.left.length + hind.right.length;
    const double ratio =
        hind_length > 0.0 ? (front.left.length + front.right.length) / hind_length : 0.0;
    const bool quadruped = ratio >= kQuadrupedLimbRatio;
    const auto name = [&](int j) { return skeleton.joint(j).name; };
    if (quadruped) {
      profile.facing = FacingMethod::kNeckHips;
      profile.neck = name(find_neck(skeleton, map, hips, front.attachment));
      for (const Limb* limb : {&front.left, &front.right, &hind.left, &hind.right}) {
        const int tip = limb->chain.back();
        profile.contacts.push_back({name(tip), skeleton.joint(tip).end_site.has_value(),
                                    kQuadrupedContactHeight, kContactVelocity});
      }
    } else {
      profile.facing = FacingMethod::kHipsAndShoulders;
      profile.left_hip = name(hind.left.upper);
      profile.right_hip = name(hind.right.upper);
      profile.left_shoulder = name(front.left.upper);
      profile.right_shoulder = name(front.right.upper);
      profile.contacts.push_back({name(hips), false, kBipedContactHeight, kContactVelocity});
      for (const Limb* limb : {&front.left, &front.right, &hind.left, &hind.right}) {
        profile.contacts.push_back(
            {name(limb->lower), false, kBipedContactHeight, kContactVelocity});
      }
    }
  }

  const std::string unit = guess_length_unit(clip);
  profile.unit_scale = unit_scale_for(unit);
  if (profile.unit_scale == 0.0) {
    problems.push_back(
        "the length unit cannot be guessed from the body size: set \"unit_scale\" (metres per "
        "file unit, e.g. 0.01 for centimetres)");
    profile.unit_scale = 0.01;
  }
  const double fps = clip.fps();
  profile.frame_rate = fps >= 1.0 ? std::round(fps) : fps;

  if (!problems.empty()) {
    throw Error("cannot derive a skeleton profile: " + join(problems, "; ") +
                ". Write a profile file (profiles/*.json are complete examples) and pass it with "
                "--profile");
  }
  return profile;
}

}  // namespace mib
