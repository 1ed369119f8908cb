#include "mib/core/mirror.h"

#include <Eigen/SVD>
#include <array>
#include <cctype>
#include <optional>

#include "mib/core/clip_ops.h"
#include "mib/core/kinematics.h"

namespace mib {
namespace {

// A naming convention as a pair of (left, right) spellings and where they may appear.
enum class Place { kAnywhere, kPrefix, kSuffix, kPrefixBeforeUpper };
struct SideRule {
  const char* left;
  const char* right;
  Place place;
};
constexpr std::array<SideRule, 15> kSideRules = {{
    {"Left", "Right", Place::kAnywhere},
    {"left", "right", Place::kAnywhere},
    {"LEFT", "RIGHT", Place::kAnywhere},
    {"_L", "_R", Place::kSuffix},
    {"_l", "_r", Place::kSuffix},
    {".L", ".R", Place::kSuffix},
    {".l", ".r", Place::kSuffix},
    {"L_", "R_", Place::kPrefix},
    {"l_", "r_", Place::kPrefix},
    {"L.", "R.", Place::kPrefix},
    {"_L_", "_R_", Place::kAnywhere},
    {" L ", " R ", Place::kAnywhere},  // 3ds Max biped: "Bip01 L Thigh"
    {"l", "r", Place::kPrefixBeforeUpper},
    {"L", "R", Place::kPrefixBeforeUpper},
    {"Lf", "Rt", Place::kPrefixBeforeUpper},
}};

// Replaces `from` by `to` at the place the rule allows; nullopt if `name` does not match there.
std::optional<std::string> apply_rule(const std::string& name, const std::string& from,
                                      const std::string& to, Place place) {
  if (name.size() <= from.size()) return std::nullopt;
  switch (place) {
    case Place::kAnywhere: {
      const size_t at = name.find(from);
      if (at == std::string::npos) return std::nullopt;
      std::string result = name;
      result.replace(at, from.size(), to);
      return result;
    }
    case Place::kPrefix:
      if (name.compare(0, from.size(), from) != 0) return std::nullopt;
      return to + name.substr(from.size());
    case Place::kSuffix:
      if (name.compare(name.size() - from.size(), from.size(), from) != 0) return std::nullopt;
      return name.substr(0, name.size() - from.size()) + to;
    case Place::kPrefixBeforeUpper:
      if (name.compare(0, from.size(), from) != 0) return std::nullopt;
      if (!std::isupper(static_cast<unsigned char>(name[from.size()]))) return std::nullopt;
      return to + name.substr(from.size());
  }
  return std::nullopt;
}

// The partner of joint `index` by the first rule whose counterpart exists; -1 if none.
// `is_left` tells whether the joint matched a rule's left spelling.
int find_partner(const Skeleton& skeleton, int index, bool* is_left) {
  const std::string& name = skeleton.joint(index).name;
  for (const SideRule& rule : kSideRules) {
    for (const bool left : {true, false}) {
      const auto candidate = apply_rule(name, left ? rule.left : rule.right,
                                        left ? rule.right : rule.left, rule.place);
      if (!candidate) continue;
      const int partner = skeleton.find(*candidate);
      if (partner >= 0 && partner != index) {
        if (is_left != nullptr) *is_left = left;
        return partner;
      }
    }
  }
  return -1;
}

Mat3 reflection(int axis) {
  Mat3 s = Mat3::Identity();
  s(axis, axis) = -1.0;
  return s;
}

// The reflection axis under which the skeleton's rest offsets are most symmetric, i.e. that best
// maps each joint's child offsets onto its mirror partner's. For a rig built symmetric about its
// own local X, Y or Z axis this makes the rest correction below the identity.
int best_local_axis(const Skeleton& skeleton, const MirrorMap& map) {
  int best = 0;
  double best_error = INFINITY;
  for (int axis = 0; axis < 3; ++axis) {
    const Mat3 s = reflection(axis);
    double error = 0.0;
    for (int j = 1; j < skeleton.num_joints(); ++j) {
      error += (skeleton.joint(j).offset - s * skeleton.joint(map[j]).offset).squaredNorm();
    }
    if (error < best_error) {
      best_error = error;
      best = axis;
    }
  }
  return best;
}

// The constant rotation A_j that makes mirrored rotations consistent with the unchanged offsets:
// the best rotation taking each child offset o_c (and the end site) to S_l o_m(c), so that
// A_j o_c = S_l o_m(c) holds exactly for a symmetric skeleton.
Mat3 rest_correction(const Skeleton& skeleton, const MirrorMap& map, const Mat3& s_local,
                     int joint) {
  std::vector<std::pair<Vec3, Vec3>> pairs;  // (from, to)
  for (const int child : skeleton.children(joint)) {
    pairs.emplace_back(skeleton.joint(child).offset, s_local * skeleton.joint(map[child]).offset);
  }
  const Joint& self = skeleton.joint(joint);
  const Joint& partner = skeleton.joint(map[joint]);
  if (self.end_site && partner.end_site) {
    pairs.emplace_back(*self.end_site, s_local * *partner.end_site);
  }
  std::erase_if(pairs, [](const auto& p) {
    return p.first.squaredNorm() < 1e-16 || p.second.squaredNorm() < 1e-16;
  });
  if (pairs.empty()) return Mat3::Identity();
  Mat3 h = Mat3::Zero();
  for (const auto& [from, to] : pairs) h += from.normalized() * to.normalized().transpose();
  Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // With a single direction (or collinear ones) the rotation about it is free; the minimal
  // rotation between the directions is the natural choice and keeps mirroring an involution.
  if (svd.singularValues()[1] < 1e-9 * svd.singularValues()[0]) {
    const Vec3 from = pairs.front().first;
    const Vec3 to = pairs.front().second;
    return Quat::FromTwoVectors(from, to).toRotationMatrix();
  }
  Mat3 d = Mat3::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixV() * d * svd.matrixU().transpose();
}

}  // namespace

MirrorMap mirror_map_from_names(const Skeleton& skeleton) {
  const int n = skeleton.num_joints();
  MirrorMap map(n);
  for (int j = 0; j < n; ++j) map[j] = j;
  for (int j = 0; j < n; ++j) {
    const int partner = find_partner(skeleton, j, nullptr);
    // Pair only when both sides agree, so the map is always an involution.
    if (partner >= 0 && find_partner(skeleton, partner, nullptr) == j) map[j] = partner;
  }
  return map;
}

bool mirror_map_from_pairs(const Skeleton& skeleton,
                           const std::vector<std::pair<std::string, std::string>>& pairs,
                           MirrorMap* out, std::string* error) {
  MirrorMap map(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j) map[j] = j;
  for (const auto& [left, right] : pairs) {
    const int a = skeleton.find(left);
    const int b = skeleton.find(right);
    for (const auto& [index, name] : {std::pair{a, left}, std::pair{b, right}}) {
      if (index < 0) {
        *error = "mirror pair names unknown joint \"" + name + "\"";
        return false;
      }
      if (map[index] != index) {
        *error = "joint \"" + name + "\" appears in more than one mirror pair";
        return false;
      }
    }
    if (a == b) {
      *error = "joint \"" + left + "\" is paired with itself";
      return false;
    }
    map[a] = b;
    map[b] = a;
  }
  *out = std::move(map);
  return true;
}

std::vector<std::pair<std::string, std::string>> mirror_pairs(const Skeleton& skeleton,
                                                              const MirrorMap& map) {
  std::vector<std::pair<std::string, std::string>> result;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int partner = map[j];
    if (partner <= j) continue;
    bool j_is_left = true;
    const int named = find_partner(skeleton, j, &j_is_left);
    if (named != partner) j_is_left = true;  // not a naming convention: keep file order
    const std::string& a = skeleton.joint(j).name;
    const std::string& b = skeleton.joint(partner).name;
    result.emplace_back(j_is_left ? a : b, j_is_left ? b : a);
  }
  return result;
}

Clip mirror_clip(const Clip& clip, const MirrorMap& map, int axis) {
  const Skeleton& skeleton = clip.skeleton;
  const int n = skeleton.num_joints();
  // Global rotations become S_w R_m(j) S_l A_j: S_w reflects the world, S_l the joint's local frame
  // (the rig's own symmetry axis), and A_j absorbs what is left of the rest-pose asymmetry.
  const Mat3 s_world = reflection(axis);
  const Mat3 s_local = reflection(best_local_axis(skeleton, map));
  std::vector<Mat3> local_factor(n);
  for (int j = 0; j < n; ++j)
    local_factor[j] = s_local * rest_correction(skeleton, map, s_local, j);

  Clip out;
  out.skeleton = skeleton;
  out.frame_time = clip.frame_time;
  out.frames.resize(clip.frames.size());
  GlobalPose global;
  GlobalPose mirrored;
  mirrored.rotations.resize(n);
  mirrored.positions.resize(n);
  for (size_t f = 0; f < clip.frames.size(); ++f) {
    forward_kinematics(skeleton, clip.frames[f], &global);
    for (int j = 0; j < n; ++j) {
      const int m = map[j];
      const Mat3 rotation = s_world * global.rotations[m].toRotationMatrix() * local_factor[j];
      mirrored.rotations[j] = Quat(rotation).normalized();
      mirrored.positions[j] = s_world * global.positions[m];
    }
    Pose& pose = out.frames[f];
    inverse_kinematics_local(skeleton, mirrored, &pose);
    // A joint whose partner's translation is its rest offset (not animated) keeps its own rest
    // offset exactly, as Pose requires, even where the rig is not perfectly symmetric.
    for (int j = 1; j < n; ++j) {
      const int m = map[j];
      const Vec3& offset = skeleton.joint(m).offset;
      if ((clip.frames[f].translations[m] - offset).norm() <= 1e-9 * (1.0 + offset.norm())) {
        pose.translations[j] = skeleton.joint(j).offset;
      }
    }
  }
  make_quaternions_continuous(&out);
  return out;
}

}  // namespace mib
