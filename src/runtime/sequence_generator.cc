#include "mib/runtime/sequence_generator.h"

namespace mib {

bool generate_sequence(InBetweeningController* controller, const MotionSequence& context,
                       int start_frame, std::span<const SequenceKey> keys, GeneratedSequence* out,
                       std::string* error) {
  *out = {};
  if (keys.empty()) {
    *error = "no keyframes to in-between";
    return false;
  }
  int previous = 0;
  for (size_t k = 0; k < keys.size(); ++k) {
    if (keys[k].frame <= previous) {
      *error = "key " + std::to_string(k + 1) + " is at frame " + std::to_string(keys[k].frame) +
               ", which is not after " +
               (k == 0 ? std::string("the start (frame 0)")
                       : "key " + std::to_string(k) + " (frame " + std::to_string(previous) + ")");
      out->failed_key = static_cast<int>(k);
      return false;
    }
    previous = keys[k].frame;
  }
  if (!controller->start(context, start_frame, error)) return false;
  const int total = keys.back().frame + 1;
  out->frames.reserve(static_cast<size_t>(total));
  auto record = [&] {
    out->frames.push_back(controller->pose());
    out->roots.push_back(controller->root().position);
    const std::span<const float> c = controller->held_contacts();
    out->contacts.emplace_back(c.begin(), c.end());
  };
  record();
  for (size_t k = 0; k < keys.size(); ++k) {
    const SequenceKey& key = keys[k];
    if (!controller->set_target(key.pose, key.frame - controller->frame(), key.style, error)) {
      *error = "key " + std::to_string(k + 1) + ": " + *error;
      out->failed_key = static_cast<int>(k);
      return false;
    }
    const size_t segment_start = out->frames.size();
    while (controller->has_target()) {
      controller->step();
      record();
    }
    // Segment at a time: the segment just generated is finished (arrival error, foot plants).
    const std::span<GlobalPose> segment(out->frames.begin() + segment_start, out->frames.end());
    const std::span<const std::vector<float>> held(out->contacts.begin() + segment_start,
                                                   out->contacts.end());
    if (!controller->finish_segment(segment, held)) {
      *error = "key " + std::to_string(k + 1) + ": the segment's frames were not all recorded";
      out->failed_key = static_cast<int>(k);
      return false;
    }
    out->reach.push_back(controller->last_reach_error());
  }
  return true;
}

}  // namespace mib
