#include "mib/authoring/clip_frame_cache.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "mib/offline/bvh.h"
#include "mib/offline/error.h"

namespace mib {

const ClipFrameCache::Entry& ClipFrameCache::get(const ClipFrameRef& ref, const std::string& what) {
  const std::string key = ref.clip + (ref.mirror ? "#mirror" : "");
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(ref.clip, ec)) {
    throw Error(fmt::format("{}: {}: no such file", what, ref.clip));
  }
  const Clip clip = read_bvh(ref.clip);
  if (const std::string problem = skeleton_mismatch(model_, clip.skeleton); !problem.empty()) {
    throw Error(fmt::format("{}: {}: not the model's skeleton ({})", what, ref.clip, problem));
  }
  Entry entry;
  entry.file_fps = clip.fps();
  entry.file_frames = clip.num_frames();
  MotionSequenceOptions options;
  options.mirrored = ref.mirror;
  std::string error;
  if (!build_motion_sequence(clip, model_.profile, options, &entry.sequence, &error)) {
    throw Error(fmt::format("{}: {}: {}", what, ref.clip, error));
  }
  return cache_.emplace(key, std::move(entry)).first->second;
}

int ClipFrameCache::frame_of(const ClipFrameRef& ref, const std::string& what) {
  const Entry& entry = get(ref, what);
  if (ref.frame < 0 || ref.frame >= entry.file_frames) {
    throw Error(fmt::format("{}: {}: frame {} is out of range (the clip has frames 0..{})", what,
                            ref.clip, ref.frame, entry.file_frames - 1));
  }
  const int frame =
      static_cast<int>(std::lround(ref.frame * entry.sequence.fps() / entry.file_fps));
  return std::min(frame, entry.sequence.num_frames() - 1);
}

}  // namespace mib
