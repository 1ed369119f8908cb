// BVH writer.
//
// Each joint is written with its own channel layout where that layout can carry the joint's motion:
//   - rotations need exactly three rotation channels about distinct axes (any order); otherwise
//     (none, one, two, repeated axes) the joint gets "Zrotation Yrotation Xrotation" after its
//     position channels;
//   - a translation component that some frame moves away from the rest offset needs a position
//     channel; a joint lacking one gets "Xposition Yposition Zposition" in front of its rotations.
// Joints without a layout get the default one (see bvh.h). Positions and offsets are written in the
// shortest form that reads back to the same double; rotations are recomputed as Euler angles from
// quaternions and written with 12 significant digits, far below the 1e-4 round-trip budget.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib {

namespace {

constexpr std::array<std::string_view, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                           "Xrotation", "Yrotation", "Zrotation"};

bool is_position(Channel c) { return static_cast<int>(c) < 3; }
int axis_of(Channel c) { return static_cast<int>(c) % 3; }

// What is written for one joint: its channels and, for the rotation channels, the Euler order.
struct JointLayout {
  std::vector<Channel> channels;
  EulerOrder order;
};

bool has_three_distinct_rotations(const std::vector<Channel>& channels) {
  std::array<bool, 3> seen = {false, false, false};
  int count = 0;
  for (const Channel c : channels) {
    if (is_position(c)) continue;
    if (count == 3 || seen[axis_of(c)]) return false;
    seen[axis_of(c)] = true;
    ++count;
  }
  return count == 3;
}

JointLayout choose_layout(const Clip& clip, int index) {
  const Joint& joint = clip.skeleton.joint(index);
  JointLayout layout;
  if (joint.channels.empty()) {
    if (index == 0)
      layout.channels = {Channel::kXposition, Channel::kYposition, Channel::kZposition};
    layout.channels.insert(layout.channels.end(),
                           {Channel::kZrotation, Channel::kYrotation, Channel::kXrotation});
  } else if (has_three_distinct_rotations(joint.channels)) {
    layout.channels = joint.channels;
  } else {
    for (const Channel c : joint.channels) {
      if (is_position(c)) layout.channels.push_back(c);
    }
    layout.channels.insert(layout.channels.end(),
                           {Channel::kZrotation, Channel::kYrotation, Channel::kXrotation});
  }

  // A translation component without a position channel is read back as the rest offset; if any
  // frame says otherwise, write all three positions rather than lose the motion.
  std::array<bool, 3> covered = {false, false, false};
  for (const Channel c : layout.channels) {
    if (is_position(c)) covered[axis_of(c)] = true;
  }
  bool lossy = false;
  for (int axis = 0; axis < 3 && !lossy; ++axis) {
    if (covered[axis]) continue;
    const double rest = joint.offset[axis];
    const double tolerance = 1e-9 * (1.0 + std::abs(rest));
    for (const Pose& pose : clip.frames) {
      if (std::abs(pose.translations[index][axis] - rest) > tolerance) {
        lossy = true;
        break;
      }
    }
  }
  if (lossy) {
    std::vector<Channel> channels = {Channel::kXposition, Channel::kYposition, Channel::kZposition};
    for (const Channel c : layout.channels) {
      if (!is_position(c)) channels.push_back(c);
    }
    layout.channels = std::move(channels);
  }

  int k = 0;
  for (const Channel c : layout.channels) {
    if (!is_position(c)) layout.order.axes[k++] = axis_of(c);
  }
  return layout;
}

void check_name(const std::string& name) {
  const auto bad = [&](const char* why) {
    throw Error("cannot write BVH: joint name \"" + name + "\" " + why);
  };
  if (name.empty()) bad("is empty");
  const auto front = static_cast<unsigned char>(name.front());
  const auto back = static_cast<unsigned char>(name.back());
  if (front == ' ' || front == '\t' || back == ' ' || back == '\t') {
    bad("starts or ends with whitespace");
  }
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '{' || c == '}') bad("contains a brace");
    if ((c < 0x20 && c != '\t') || c == 0x7f) bad("contains a control character");
  }
}

void check_clip(const Clip& clip) {
  if (const std::string error = clip.skeleton.validate(); !error.empty()) {
    throw Error("cannot write BVH: " + error);
  }
  if (!std::isfinite(clip.frame_time) || clip.frame_time <= 0.0) {
    throw Error("cannot write BVH: the frame time must be positive and finite");
  }
  const std::size_t joints = static_cast<std::size_t>(clip.skeleton.num_joints());
  for (int f = 0; f < clip.num_frames(); ++f) {
    const Pose& pose = clip.frames[f];
    const std::string where = "cannot write BVH: frame " + std::to_string(f);
    if (pose.rotations.size() != joints || pose.translations.size() != joints) {
      throw Error(where + " does not have one rotation and translation per joint");
    }
    for (std::size_t j = 0; j < joints; ++j) {
      const double norm = pose.rotations[j].norm();
      if (!pose.translations[j].allFinite() || !std::isfinite(norm) || norm < 1e-9) {
        throw Error(where + ", joint \"" + clip.skeleton.joint(static_cast<int>(j)).name +
                    "\": the rotation or translation is not finite");
      }
    }
  }
}

class BvhFormatter {
 public:
  explicit BvhFormatter(const Clip& clip) : clip_(clip) {}

  std::string format() {
    const Skeleton& skeleton = clip_.skeleton;
    const int num_joints = skeleton.num_joints();
    for (int j = 0; j < num_joints; ++j) check_name(skeleton.joint(j).name);
    layouts_.reserve(static_cast<std::size_t>(num_joints));
    std::size_t num_values = 0;
    for (int j = 0; j < num_joints; ++j) {
      layouts_.push_back(choose_layout(clip_, j));
      num_values += layouts_.back().channels.size();
    }
    // About 10 characters per value; a guess that saves most reallocations.
    out_.reserve(200 * static_cast<std::size_t>(num_joints) +
                 10 * num_values * static_cast<std::size_t>(clip_.num_frames()));
    out_ += "HIERARCHY\n";
    write_hierarchy();
    out_ += "MOTION\nFrames: ";
    out_ += std::to_string(clip_.num_frames());
    out_ += "\nFrame Time: ";
    write_shortest(clip_.frame_time);
    out_ += '\n';
    for (const Pose& pose : clip_.frames) write_frame(pose);
    return std::move(out_);
  }

 private:
  // Depth-first, children in index order, without recursion (skeletons can be deep).
  void write_hierarchy() {
    const Skeleton& skeleton = clip_.skeleton;
    const int num_joints = skeleton.num_joints();
    std::vector<std::vector<int>> children(static_cast<std::size_t>(num_joints));
    for (int j = 1; j < num_joints; ++j) children[skeleton.joint(j).parent].push_back(j);

    struct Open {
      int joint;
      std::size_t next_child;
    };
    std::vector<Open> stack;
    open_joint(0, 0);
    stack.push_back({0, 0});
    while (!stack.empty()) {
      Open& top = stack.back();
      const std::vector<int>& kids = children[top.joint];
      const int depth = static_cast<int>(stack.size());
      if (top.next_child < kids.size()) {
        const int child = kids[top.next_child++];
        open_joint(child, depth);
        stack.push_back({child, 0});
        continue;
      }
      const Joint& joint = skeleton.joint(top.joint);
      if (joint.end_site) {
        indent(depth);
        out_ += "End Site\n";
        indent(depth);
        out_ += "{\n";
        indent(depth + 1);
        out_ += "OFFSET";
        write_vector(*joint.end_site);
        indent(depth);
        out_ += "}\n";
      }
      indent(depth - 1);
      out_ += "}\n";
      stack.pop_back();
    }
  }

  void open_joint(int index, int depth) {
    const Joint& joint = clip_.skeleton.joint(index);
    order_.push_back(index);
    indent(depth);
    out_ += index == 0 ? "ROOT " : "JOINT ";
    out_ += joint.name;
    out_ += '\n';
    indent(depth);
    out_ += "{\n";
    indent(depth + 1);
    out_ += "OFFSET";
    write_vector(joint.offset);
    indent(depth + 1);
    const std::vector<Channel>& channels = layouts_[index].channels;
    out_ += "CHANNELS ";
    out_ += std::to_string(channels.size());
    for (const Channel c : channels) {
      out_ += ' ';
      out_ += kChannelNames[static_cast<int>(c)];
    }
    out_ += '\n';
  }

  void write_frame(const Pose& pose) {
    bool first = true;
    for (const int j : order_) {
      const JointLayout& layout = layouts_[j];
      Vec3 angles = Vec3::Zero();
      if (layout.channels.size() > 0) angles = euler_from_quat(pose.rotations[j], layout.order);
      int k = 0;
      for (const Channel c : layout.channels) {
        if (!first) out_ += ' ';
        first = false;
        if (is_position(c)) {
          write_shortest(pose.translations[j][axis_of(c)]);
        } else {
          write_angle(radians_to_degrees(angles[k++]));
        }
      }
    }
    out_ += '\n';
  }

  void indent(int depth) { out_.append(static_cast<std::size_t>(depth), '\t'); }

  void write_vector(const Vec3& v) {
    for (int i = 0; i < 3; ++i) {
      out_ += ' ';
      write_shortest(v[i]);
    }
    out_ += '\n';
  }

  // -0 is written as 0: the same value, and an Euler angle of an identity rotation comes out as
  // -0 often enough to clutter the files.
  void write_shortest(double value) {
    if (value == 0.0) value = 0.0;
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out_.append(buffer, result.ptr);
  }

  void write_angle(double degrees) {
    if (degrees == 0.0) degrees = 0.0;
    char buffer[32];
    const auto result =
        std::to_chars(buffer, buffer + sizeof buffer, degrees, std::chars_format::general, 12);
    out_.append(buffer, result.ptr);
  }

  const Clip& clip_;
  std::vector<JointLayout> layouts_;
  std::vector<int> order_;  // joints in the order they are written
  std::string out_;
};

}  // namespace

std::string format_bvh(const Clip& clip) {
  check_clip(clip);
  return BvhFormatter(clip).format();
}

void write_bvh(const Clip& clip, const std::string& path) {
  write_file_atomically(path, format_bvh(clip));
}

}  // namespace mib
