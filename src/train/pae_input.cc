#include "mib/train/pae_input.h"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "mib/core/filter.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"

namespace mib::train {

Eigen::MatrixXf pae_input_curves(const MotionSequence& sequence, double cutoff_hz) {
  const Eigen::MatrixXf velocities = root_relative_joint_velocities(sequence);
  if (cutoff_hz <= 0.0) return velocities;
  return butterworth_lowpass_zero_phase(velocities, sequence.fps(), cutoff_hz);
}

void copy_pae_window(const Eigen::MatrixXf& curves, int frame, int samples, float* out) {
  const int frames = static_cast<int>(curves.rows());
  const int half = samples / 2;
  // Column-major storage keeps each channel's frames contiguous, so the inner loop is a clamped
  // gather from one column.
  for (Eigen::Index c = 0; c < curves.cols(); ++c) {
    const float* column = curves.data() + c * frames;
    float* row = out + c * samples;
    for (int t = 0; t < samples; ++t) {
      row[t] = column[std::clamp(frame - half + t, 0, frames - 1)];
    }
  }
}

std::vector<PaeClip> read_pae_clips(const std::vector<std::string>& paths,
                                    const SkeletonProfile& profile, double cutoff_hz, bool mirrored,
                                    int threads, const PaeReadProgress& progress) {
  const int copies = mirrored ? 2 : 1;
  std::vector<PaeClip> clips(paths.size() * copies);
  std::vector<std::exception_ptr> errors(paths.size());
  std::atomic<size_t> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto work = [&] {
    for (size_t i = next++; i < paths.size(); i = next++) {
      try {
        const Clip clip = read_bvh(paths[i]);
        for (int copy = 0; copy < copies; ++copy) {
          MotionSequenceOptions options;
          options.mirrored = copy == 1;
          MotionSequence sequence;
          std::string error;
          if (!build_motion_sequence(clip, profile, options, &sequence, &error)) {
            throw Error(fmt::format("{}: the profile \"{}\" does not fit this clip: {}", paths[i],
                                    profile.name, error));
          }
          PaeClip& out = clips[i * copies + copy];
          out.path = paths[i];
          out.mirrored = options.mirrored;
          out.num_joints = sequence.clip.skeleton.num_joints();
          out.curves = pae_input_curves(sequence, cutoff_hz);
        }
      } catch (...) {
        errors[i] = std::current_exception();
      }
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++done, static_cast<int>(paths.size()));
      }
    }
  };
  const int workers = std::clamp(threads, 1, std::max(1, static_cast<int>(paths.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& thread : pool) thread.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  for (size_t i = 1; i < clips.size(); ++i) {
    if (clips[i].num_joints != clips[0].num_joints) {
      throw Error(fmt::format(
          "{} has {} joints but {} has {}: one phase model reads one skeleton; train separate "
          "models per skeleton",
          clips[i].path, clips[i].num_joints, clips[0].path, clips[0].num_joints));
    }
  }
  return clips;
}

}  // namespace mib::train
