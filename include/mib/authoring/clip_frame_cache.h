// Clips a keys file (or a request of the authoring tool) takes its poses from, read once and kept
// as motion sequences of one model's character.
#ifndef MIB_AUTHORING_CLIP_FRAME_CACHE_H_
#define MIB_AUTHORING_CLIP_FRAME_CACHE_H_

#include <map>
#include <string>

#include "mib/core/motion_sequence.h"
#include "mib/offline/keys_file.h"
#include "mib/runtime/model.h"

namespace mib {

class ClipFrameCache {
 public:
  // `model` must outlive the cache.
  explicit ClipFrameCache(const RuntimeModel& model) : model_(model) {}

  struct Entry {
    MotionSequence sequence;  // at the model's frame rate, mirrored when the reference says so
    double file_fps = 30.0;
    int file_frames = 0;
  };

  // The clip of `ref` (read on first use). Throws Error starting with `what` when the file is
  // missing, unreadable, or not the model's skeleton.
  const Entry& get(const ClipFrameRef& ref, const std::string& what);

  // The frame of the sequence (model frame rate) that file frame `ref.frame` becomes. Throws
  // Error when the frame is out of range.
  int frame_of(const ClipFrameRef& ref, const std::string& what);

 private:
  const RuntimeModel& model_;
  std::map<std::string, Entry> cache_;
};

}  // namespace mib

#endif  // MIB_AUTHORING_CLIP_FRAME_CACHE_H_
