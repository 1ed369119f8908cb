#include "mib/runtime/delta_mirror_average.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "mib/core/clip.h"
#include "mib/core/pose_interpolation.h"

namespace mib {

DeltaMirrorAverage::DeltaMirrorAverage(const DeltaInterpolator& network, Skeleton skeleton,
                                       MirrorMap map)
    : network_(network), skeleton_(std::move(skeleton)), map_(std::move(map)) {
  if (std::string e = delta_skeleton_mismatch(network_.model(), skeleton_); !e.empty()) {
    throw std::invalid_argument("mirror averaging: not the model's skeleton: " + e);
  }
  const int n = skeleton_.num_joints();
  bool involution = static_cast<int>(map_.size()) == n;
  for (int j = 0; involution && j < n; ++j) {
    const int m = map_[static_cast<size_t>(j)];
    involution = m >= 0 && m < n && map_[static_cast<size_t>(m)] == j;
  }
  if (!involution) {
    throw std::invalid_argument("mirror averaging: the mirror map does not pair the " +
                                std::to_string(n) + " joints with each other");
  }
}

std::vector<std::vector<Pose>> DeltaMirrorAverage::in_between(
    std::span<const DeltaRequest> requests) const {
  const int context_frames = network_.model().shape.context_frames;
  for (const DeltaRequest& request : requests) {
    if (std::string e = network_.check(request); !e.empty()) throw std::invalid_argument(e);
  }
  // Each window (the context the model reads, then the key) as a clip, mirrored.
  std::vector<Clip> mirrored(requests.size());
  std::vector<DeltaRequest> mirrored_requests(requests.size());
  for (size_t i = 0; i < requests.size(); ++i) {
    const DeltaRequest& request = requests[i];
    Clip window;
    window.skeleton = skeleton_;
    window.frames.assign(request.context.end() - context_frames, request.context.end());
    window.frames.push_back(*request.target);
    mirrored[i] = mirror_clip(window, map_);
    const std::vector<Pose>& frames = mirrored[i].frames;
    mirrored_requests[i] = {std::span<const Pose>(frames.data(), frames.size() - 1), &frames.back(),
                            request.length};
  }
  std::vector<std::vector<Pose>> out = network_.in_between(requests);
  const std::vector<std::vector<Pose>> reflected = network_.in_between(mirrored_requests);
  for (size_t i = 0; i < requests.size(); ++i) {
    Clip gap;
    gap.skeleton = skeleton_;
    gap.frames = reflected[i];
    const Clip back = mirror_clip(gap, map_);
    for (size_t f = 0; f < out[i].size(); ++f) {
      out[i][f] = interpolate_pose(out[i][f], back.frames[f], 0.5);
    }
  }
  return out;
}

}  // namespace mib
