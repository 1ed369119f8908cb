// Scene import through assimp (FBX, glTF/GLB, COLLADA and whatever else assimp reads).
//
// Which nodes are joints: every node that the first animation animates and every bone of a skinned
// mesh, plus the nodes that connect them (their lowest common ancestor becomes the root joint).
// Nodes named "..._$AssimpFbx$_..." are pivot helpers that assimp's FBX importer inserts when it
// keeps FBX pivots; we ask it not to (AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS = false), and any helper
// that still appears is folded into its joint rather than becoming one. Every other non-joint node
// is folded too: joint transforms are taken from world matrices, so whatever lies between two
// joints (or above the root, such as an FBX RootNode or an armature object with an axis or unit
// conversion) is baked into the joint below it.
//
// Per sampled frame, each node's local matrix comes from its animation channel (keys interpolated:
// lerp for positions and scales, shortest-arc slerp for rotations; clamped outside the keyed range)
// or from its static transform; world matrices follow by multiplication, and mib's local rotation
// and translation of a joint are its world transform relative to its parent joint's:
//   R_local = R_parent^T R_joint,  t_local = R_parent^T (p_joint - p_parent).
// World positions are therefore exact; rotations are the rotation part of the world matrices, exact
// for rigid and uniformly scaled rigs and the nearest rotation under non-uniform scale or shear
// (which mib, having no scale, cannot represent). Offsets come from the same computation on the
// nodes' static transforms. A leaf joint's non-joint leaf child (preferably one named "*_end",
// "*End" or "*Nub", as write_glb and many exporters name bone tips) becomes its end site.
//
// Units are the file's own: assimp reports glTF in metres, and FBX in the file's units (usually
// centimetres; assimp only converts them with AI_CONFIG_FBX_CONVERT_TO_M or aiProcess_GlobalScale,
// neither of which is used here). Axes are not converted either: assimp keeps the FBX file's axes.
#include "mib/offline/scene_import.h"

#include <assimp/anim.h>
#include <assimp/config.h>
#include <assimp/scene.h>

#include <Eigen/SVD>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "mib/core/clip_ops.h"
#include "mib/offline/error.h"

namespace mib {
namespace {

using Mat4 = Eigen::Matrix4d;

constexpr std::string_view kFbxHelperMarker = "_$AssimpFbx$_";

bool is_fbx_helper(std::string_view name) { return name.find(kFbxHelperMarker) != name.npos; }

Mat4 to_eigen(const aiMatrix4x4& m) {
  Mat4 out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

Vec3 to_eigen(const aiVector3D& v) { return {v.x, v.y, v.z}; }
Quat to_eigen(const aiQuaternion& q) { return Quat(q.w, q.x, q.y, q.z).normalized(); }

// The rotation part of a (possibly scaled) linear map: columns normalised if that makes it
// orthonormal, otherwise the nearest rotation (polar decomposition through the SVD).
Quat rotation_of(const Eigen::Matrix3d& linear) {
  Eigen::Matrix3d m = linear;
  for (int c = 0; c < 3; ++c) {
    const double norm = m.col(c).norm();
    if (norm > 0) m.col(c) /= norm;
  }
  if (m.determinant() < 0) m.col(0) = -m.col(0);  // a mirroring scale: keep a proper rotation
  if (!(m.transpose() * m).isIdentity(1e-9)) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(linear, Eigen::ComputeFullU | Eigen::ComputeFullV);
    m = svd.matrixU() * svd.matrixV().transpose();
    if (m.determinant() < 0) {
      Eigen::Matrix3d u = svd.matrixU();
      u.col(2) = -u.col(2);
      m = u * svd.matrixV().transpose();
    }
  }
  return Quat(m).normalized();
}

// Translation, rotation and scale of a static node transform: the defaults for a channel that has
// keys for only some of them.
struct Trs {
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();
};

Trs decompose(const Mat4& m) {
  Trs trs;
  trs.translation = m.block<3, 1>(0, 3);
  const Eigen::Matrix3d linear = m.block<3, 3>(0, 0);
  for (int c = 0; c < 3; ++c) trs.scale[c] = linear.col(c).norm();
  if (linear.determinant() < 0) trs.scale[0] = -trs.scale[0];
  trs.rotation = rotation_of(linear);
  return trs;
}

Mat4 compose(const Vec3& translation, const Quat& rotation, const Vec3& scale) {
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) = rotation.toRotationMatrix() * scale.asDiagonal();
  m.block<3, 1>(0, 3) = translation;
  return m;
}

// Interpolated value of a key track at `time` (ticks), clamped to the first and last keys. A time
// within `snap` ticks of a key takes the key's value: key times stored as float are off by up to
// ~1e-4 frames late in a long clip, and sampling at a file's own rate should return its keys, not
// blends of them with their neighbours.
template <typename Key, typename Value, typename Convert, typename Blend>
Value sample_track(const Key* keys, unsigned count, double time, double snap, const Value& fallback,
                   Convert convert, Blend blend) {
  if (count == 0) return fallback;
  if (count == 1 || time <= keys[0].mTime) return convert(keys[0].mValue);
  if (time >= keys[count - 1].mTime) return convert(keys[count - 1].mValue);
  const Key* next = std::upper_bound(keys, keys + count, time,
                                     [](double t, const Key& key) { return t < key.mTime; });
  const Key* previous = next - 1;
  if (time - previous->mTime <= snap) return convert(previous->mValue);
  if (next->mTime - time <= snap) return convert(next->mValue);
  const double alpha = (time - previous->mTime) / (next->mTime - previous->mTime);
  return blend(convert(previous->mValue), convert(next->mValue), alpha);
}

Vec3 lerp(const Vec3& a, const Vec3& b, double alpha) { return a + (b - a) * alpha; }

Mat4 sample_channel(const aiNodeAnim& channel, double time, double snap, const Trs& rest) {
  auto vec = [](const aiVector3D& v) { return to_eigen(v); };
  auto quat = [](const aiQuaternion& q) { return to_eigen(q); };
  const Vec3 translation = sample_track(channel.mPositionKeys, channel.mNumPositionKeys, time, snap,
                                        rest.translation, vec, lerp);
  const Quat rotation = sample_track(
      channel.mRotationKeys, channel.mNumRotationKeys, time, snap, rest.rotation, quat,
      [](const Quat& a, const Quat& b, double alpha) { return a.slerp(alpha, b).normalized(); });
  const Vec3 scale = sample_track(channel.mScalingKeys, channel.mNumScalingKeys, time, snap,
                                  rest.scale, vec, lerp);
  return compose(translation, rotation, scale);
}

// The scene's node tree, flattened in depth-first pre-order (so parents come first).
struct FlatNode {
  const aiNode* node = nullptr;
  int parent = -1;
  int depth = 0;
  std::string name;
  Mat4 rest_local = Mat4::Identity();
  Trs rest_trs;
  const aiNodeAnim* channel = nullptr;
  bool needed = false;  // an ancestor of (or itself) a joint or end site: its world matrix is used
};

void flatten(const aiNode* node, int parent, int depth, std::vector<FlatNode>* out) {
  FlatNode flat;
  flat.node = node;
  flat.parent = parent;
  flat.depth = depth;
  flat.name = node->mName.C_Str();
  flat.rest_local = to_eigen(node->mTransformation);
  flat.rest_trs = decompose(flat.rest_local);
  out->push_back(flat);
  const int index = static_cast<int>(out->size()) - 1;
  for (unsigned i = 0; i < node->mNumChildren; ++i) {
    flatten(node->mChildren[i], index, depth + 1, out);
  }
}

int lowest_common_ancestor(const std::vector<FlatNode>& nodes, int a, int b) {
  while (nodes[a].depth > nodes[b].depth) {
    a = nodes[a].parent;
  }
  while (nodes[b].depth > nodes[a].depth) {
    b = nodes[b].parent;
  }
  while (a != b) {
    a = nodes[a].parent;
    b = nodes[b].parent;
  }
  return a;
}

bool looks_like_tip(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower.ends_with("end") || lower.ends_with("nub") || lower.ends_with("tip");
}

// assimp counts time in ticks: for FBX (and BVH) a tick is one frame of the file's time mode, for
// glTF a millisecond; 0 means the file did not say, and ticks are then taken as frames at 30 fps.
double ticks_per_second_of(const aiAnimation& animation) {
  return animation.mTicksPerSecond > 0 ? animation.mTicksPerSecond : 30.0;
}

// The sampling rate when the caller gives none: the key rate of the most densely keyed track,
// which for baked motion capture is the frame rate. Key times are often stored as float, so for
// evenly spaced keys the spacing is the track's span over its key count (precise to ~1e-7, where
// the smallest gap alone is off by ~1e-5, too much for LaFAN1's 30.0003 fps). The file's time mode
// is not trusted alone: exporters write one that need not match the keys (assimp's FBX exporter
// always writes 24 fps). Unevenly keyed tracks (keyframe-reduced curves) fall back to a ticks per
// second that looks like a frame rate, then to the smallest gap, then to 30 fps.
double default_fps(const aiAnimation& animation) {
  const double ticks_per_second = ticks_per_second_of(animation);
  std::vector<double> times;  // key times of the densest track
  auto consider = [&times](const auto* keys, unsigned count) {
    if (count <= times.size()) return;
    times.resize(count);
    for (unsigned k = 0; k < count; ++k) times[k] = keys[k].mTime;
  };
  for (unsigned c = 0; c < animation.mNumChannels; ++c) {
    const aiNodeAnim& channel = *animation.mChannels[c];
    consider(channel.mRotationKeys, channel.mNumRotationKeys);
    consider(channel.mPositionKeys, channel.mNumPositionKeys);
  }
  const bool frame_like = ticks_per_second >= 10.0 && ticks_per_second <= 240.0;
  if (times.size() < 2) return frame_like ? ticks_per_second : 30.0;
  double min_spacing = std::numeric_limits<double>::infinity();
  for (size_t k = 1; k < times.size(); ++k) {
    min_spacing = std::min(min_spacing, times[k] - times[k - 1]);
  }
  const double mean_spacing =
      (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  double spacing = 0.0;
  if (min_spacing > 0.99 * mean_spacing) {
    spacing = mean_spacing;
  } else if (frame_like) {
    return ticks_per_second;
  } else {
    spacing = min_spacing;
  }
  if (!(spacing > 0)) return 30.0;
  double fps = ticks_per_second / spacing;
  const double nearest = std::round(fps);
  if (std::abs(fps - nearest) < 1e-6 * nearest) fps = nearest;  // float noise, not a real rate
  return fps >= 1.0 && fps <= 1000.0 ? fps : 30.0;
}

std::string unique_name(std::string name, int index, std::set<std::string>* used) {
  if (name.empty()) name = "joint" + std::to_string(index);
  std::string candidate = name;
  for (int n = 2; used->count(candidate) > 0; ++n) candidate = name + "_" + std::to_string(n);
  used->insert(candidate);
  return candidate;
}

}  // namespace

Clip import_scene(const std::string& path, const SceneImportOptions& options) {
  if (!(options.fps >= 0) || !std::isfinite(options.fps)) {
    throw Error(path + ": sampling rate must be a positive number (or 0 for the file's own)");
  }
  std::error_code ignored;
  if (!std::filesystem::is_regular_file(path, ignored)) {
    throw Error(path + ": cannot open file (no such file)");
  }

  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  // Only the node tree, the bones and the animation matter here.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_MATERIALS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_TEXTURES, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_CAMERAS, false);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_READ_LIGHTS, false);
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(path + ": cannot import: " + importer.GetErrorString());
  }
  if (scene->mNumAnimations == 0) {
    throw Error(path + ": holds no animation");
  }
  const aiAnimation& animation = *scene->mAnimations[0];

  std::vector<FlatNode> nodes;
  flatten(scene->mRootNode, -1, 0, &nodes);
  std::map<std::string, int> by_name;  // first node of each name, as assimp binds channels
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    by_name.emplace(nodes[i].name, i);
  }

  // Joint candidates: animated nodes (a helper's owner instead of the helper) and mesh bones.
  std::set<int> candidates;
  for (unsigned c = 0; c < animation.mNumChannels; ++c) {
    const aiNodeAnim* channel = animation.mChannels[c];
    const std::string name = channel->mNodeName.C_Str();
    const auto node = by_name.find(name);
    if (node == by_name.end()) continue;  // a channel for a node that does not exist
    nodes[node->second].channel = channel;
    const size_t marker = name.find(kFbxHelperMarker);
    const auto owner = marker == name.npos ? node : by_name.find(name.substr(0, marker));
    if (owner != by_name.end()) candidates.insert(owner->second);
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const auto node = by_name.find(mesh->mBones[b]->mName.C_Str());
      if (node != by_name.end()) candidates.insert(node->second);
    }
  }
  if (candidates.empty()) {
    throw Error(path + ": holds no skeleton (no animated node and no bone)");
  }

  // The root: the candidates' lowest common ancestor; the joints: the candidates and every
  // non-helper node on the way up from them to the root.
  int root = *candidates.begin();
  for (const int c : candidates) root = lowest_common_ancestor(nodes, root, c);
  std::vector<bool> is_joint(nodes.size(), false);
  is_joint[root] = true;
  for (const int c : candidates) {
    for (int n = c; n != root; n = nodes[n].parent) {
      if (!is_fbx_helper(nodes[n].name)) is_joint[n] = true;
    }
  }

  // Pre-order keeps parents first; each joint's parent is its nearest joint ancestor.
  std::vector<int> joint_nodes;
  std::vector<int> joint_of_node(nodes.size(), -1);
  for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
    if (!is_joint[n]) continue;
    joint_of_node[n] = static_cast<int>(joint_nodes.size());
    joint_nodes.push_back(n);
  }
  const int num_joints = static_cast<int>(joint_nodes.size());
  std::vector<int> joint_parent(num_joints, -1);
  for (int j = 1; j < num_joints; ++j) {
    int n = nodes[joint_nodes[j]].parent;
    while (joint_of_node[n] < 0) n = nodes[n].parent;
    joint_parent[j] = joint_of_node[n];
  }

  // End sites: for each leaf joint, a non-joint leaf child without meshes.
  std::vector<bool> has_joint_child(num_joints, false);
  for (int j = 1; j < num_joints; ++j) {
    has_joint_child[joint_parent[j]] = true;
  }
  std::vector<int> end_node(num_joints, -1);
  for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
    const FlatNode& flat = nodes[n];
    if (is_joint[n] || flat.parent < 0) continue;
    const int j = joint_of_node[flat.parent];
    if (j < 0 || has_joint_child[j]) continue;
    if (flat.node->mNumChildren > 0 || flat.node->mNumMeshes > 0) continue;
    int& chosen = end_node[j];
    if (chosen < 0 || (looks_like_tip(flat.name) && !looks_like_tip(nodes[chosen].name))) {
      chosen = n;
    }
  }

  for (int j = 0; j < num_joints; ++j) {
    for (int n = joint_nodes[j]; n >= 0 && !nodes[n].needed; n = nodes[n].parent) {
      nodes[n].needed = true;
    }
    if (end_node[j] >= 0) {
      nodes[end_node[j]].needed = true;
    }
  }

  // World matrices of the needed nodes, from their static transforms or sampled at `time`.
  std::vector<Mat4> world(nodes.size(), Mat4::Identity());
  double snap = 0.0;  // ticks; set once the sampling rate is known
  auto compute_world = [&](bool animated, double time) {
    for (size_t n = 0; n < nodes.size(); ++n) {
      const FlatNode& flat = nodes[n];
      if (!flat.needed) continue;
      const Mat4 local = animated && flat.channel != nullptr
                             ? sample_channel(*flat.channel, time, snap, flat.rest_trs)
                             : flat.rest_local;
      world[n] = flat.parent < 0 ? local : world[flat.parent] * local;
    }
  };
  // A joint's local rotation and translation relative to its parent joint, from world matrices.
  auto local_of = [&](int j, Quat* rotation, Vec3* translation) {
    const Mat4& mine = world[joint_nodes[j]];
    const Quat my_rotation = rotation_of(mine.block<3, 3>(0, 0));
    const Vec3 my_position = mine.block<3, 1>(0, 3);
    const int parent = joint_parent[j];
    if (parent < 0) {
      *rotation = my_rotation;
      *translation = my_position;
      return;
    }
    const Mat4& theirs = world[joint_nodes[parent]];
    const Quat parent_rotation = rotation_of(theirs.block<3, 3>(0, 0));
    *rotation = (parent_rotation.conjugate() * my_rotation).normalized();
    *translation = parent_rotation.conjugate() * (my_position - theirs.block<3, 1>(0, 3));
  };

  // The skeleton, from the static transforms.
  compute_world(false, 0.0);
  std::vector<Joint> joints(num_joints);
  std::set<std::string> used_names;
  for (int j = 0; j < num_joints; ++j) {
    Joint& joint = joints[j];
    joint.name = unique_name(nodes[joint_nodes[j]].name, j, &used_names);
    joint.parent = joint_parent[j];
    Quat unused;
    local_of(j, &unused, &joint.offset);
    if (const int e = end_node[j]; e >= 0) {
      const Mat4& mine = world[joint_nodes[j]];
      joint.end_site = rotation_of(mine.block<3, 3>(0, 0)).conjugate() *
                       (world[e].block<3, 1>(0, 3) - mine.block<3, 1>(0, 3));
    }
  }

  // The sampled range: from the first key to the last over all channels.
  double start = std::numeric_limits<double>::infinity();
  double end = -std::numeric_limits<double>::infinity();
  for (unsigned c = 0; c < animation.mNumChannels; ++c) {
    const aiNodeAnim& channel = *animation.mChannels[c];
    auto extend = [&](double t) {
      start = std::min(start, t);
      end = std::max(end, t);
    };
    if (channel.mNumPositionKeys > 0) {
      extend(channel.mPositionKeys[0].mTime);
      extend(channel.mPositionKeys[channel.mNumPositionKeys - 1].mTime);
    }
    if (channel.mNumRotationKeys > 0) {
      extend(channel.mRotationKeys[0].mTime);
      extend(channel.mRotationKeys[channel.mNumRotationKeys - 1].mTime);
    }
    if (channel.mNumScalingKeys > 0) {
      extend(channel.mScalingKeys[0].mTime);
      extend(channel.mScalingKeys[channel.mNumScalingKeys - 1].mTime);
    }
  }
  if (!std::isfinite(start)) start = end = 0.0;
  const double ticks_per_second = ticks_per_second_of(animation);
  const double fps = options.fps > 0 ? options.fps : default_fps(animation);
  // Key times often went through float: allow a thousandth of a frame of rounding at the end.
  const double span_frames = (end - start) / ticks_per_second * fps;
  if (!std::isfinite(span_frames) || span_frames > 5e7) {
    throw Error(path + ": animation too long to sample at " + std::to_string(fps) + " fps");
  }
  const int num_frames = static_cast<int>(std::floor(span_frames + 1e-3)) + 1;

  snap = 1e-3 / fps * ticks_per_second;  // a thousandth of an output frame

  Clip clip;
  clip.frame_time = 1.0 / fps;
  clip.frames.resize(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    compute_world(true, std::min(end, start + f / fps * ticks_per_second));
    Pose& pose = clip.frames[f];
    pose.rotations.resize(num_joints);
    pose.translations.resize(num_joints);
    for (int j = 0; j < num_joints; ++j) {
      local_of(j, &pose.rotations[j], &pose.translations[j]);
    }
  }

  // Channel layouts: positions on the root and on joints whose translation leaves the rest offset
  // (beyond float noise, relative to the skeleton's size); the others keep exactly the offset, as
  // Pose requires of joints without position channels.
  double size = 0.0;
  for (const Joint& joint : joints) size = std::max(size, joint.offset.norm());
  const double tolerance = 1e-5 * (size > 0 ? size : 1.0);
  const std::vector<Channel> with_position = {Channel::kXposition, Channel::kYposition,
                                              Channel::kZposition, Channel::kZrotation,
                                              Channel::kYrotation, Channel::kXrotation};
  const std::vector<Channel> rotation_only = {Channel::kZrotation, Channel::kYrotation,
                                              Channel::kXrotation};
  for (int j = 0; j < num_joints; ++j) {
    Joint& joint = joints[j];
    bool moves = j == 0;
    for (const Pose& pose : clip.frames) {
      if (moves) break;
      moves = (pose.translations[j] - joint.offset).norm() > tolerance;
    }
    joint.channels = moves ? with_position : rotation_only;
    if (!moves) {
      for (Pose& pose : clip.frames) pose.translations[j] = joint.offset;
    }
  }
  clip.skeleton = Skeleton(std::move(joints));
  make_quaternions_continuous(&clip);
  if (const std::string problem = clip.validate(); !problem.empty()) {
    throw Error(path + ": imported motion is not valid: " + problem);
  }
  return clip;
}

}  // namespace mib
