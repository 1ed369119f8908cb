// A skeleton: a tree of named joints with rest offsets, stored parents-first.
//
// Joint 0 is the root. Every other joint's parent index is smaller than its own, so a single
// forward pass over the joints visits parents before children (forward kinematics relies on it). A
// joint may carry an end site: a fixed point beyond a leaf joint (BVH "End Site"), used e.g. for
// toe tips and paws; it is not a joint and carries no channels.
//
// Offsets are in the skeleton's own units (BVH files usually use centimetres; see scale.h).
#ifndef MIB_CORE_SKELETON_H_
#define MIB_CORE_SKELETON_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mib/core/rotation.h"
#include "mib/core/types.h"

namespace mib {

// One animation channel as BVH files name them. The skeleton keeps the channel layout it was read
// with, so that writing a clip back reproduces the original file's layout.
enum class Channel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct Joint {
  std::string name;
  int parent = -1;                // index of the parent joint; -1 for the root only
  Vec3 offset = Vec3::Zero();     // rest translation relative to the parent
  std::optional<Vec3> end_site;   // offset of the end site relative to this joint, if any
  std::vector<Channel> channels;  // channel layout as read (may be empty: writers pick a default)
};

class Skeleton {
 public:
  Skeleton() = default;
  explicit Skeleton(std::vector<Joint> joints);

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const Joint& joint(int index) const { return joints_[index]; }
  Joint& mutable_joint(int index) { return joints_[index]; }
  const std::vector<Joint>& joints() const { return joints_; }

  // Index of the joint named `name`, or -1.
  int find(std::string_view name) const;
  // Indices of the direct children of `index`, in order.
  std::vector<int> children(int index) const;
  // The end of the chain from `index` down through only children (a foot's toe, a finger's tip):
  // `index` itself when it has none or several.
  int chain_end(int index) const;
  // True if the joint has any position channel (its local translation is animated).
  bool has_translation_channels(int index) const;

  // Checks the structural rules: at least one joint; joint 0 is the only root; parents come before
  // children; names are non-empty and unique; offsets are finite. Returns an empty string if valid,
  // otherwise a message naming the first broken rule.
  std::string validate() const;

 private:
  std::vector<Joint> joints_;
};

// Equal names, parents, end-site presence and offsets within `tolerance`.
bool skeletons_equal(const Skeleton& a, const Skeleton& b, double tolerance);

}  // namespace mib

#endif  // MIB_CORE_SKELETON_H_
