#include "mib/train/pae_dataset.h"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>

#include "mib/offline/error.h"

namespace mib::train {
namespace {

// FNV-1a, 64 bits: a stable hash (std::hash may differ between library versions).
std::uint64_t fnv1a(const std::string& text, std::uint64_t hash = 14695981039346656037ULL) {
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return hash;
}

}  // namespace

PaeDataset::PaeDataset(const std::vector<PaeClip>& clips, int window_samples, int min_frames)
    : samples_(window_samples) {
  for (const PaeClip& clip : clips) {
    if (clip.curves.rows() < std::max(1, min_frames)) {
      ++skipped_;
      continue;
    }
    if (clip.curves.cols() != 3 * clip.num_joints) {
      throw Error(fmt::format("{}: {} curves for {} joints", clip.path, clip.curves.cols(),
                              clip.num_joints));
    }
    if (clips_.empty()) {
      num_joints_ = clip.num_joints;
    } else if (clip.num_joints != num_joints_) {
      throw Error(fmt::format("{} has {} joints but {} has {}: one phase model reads one skeleton",
                              clip.path, clip.num_joints, clips_.front()->path, num_joints_));
    }
    clips_.push_back(&clip);
    offsets_.push_back(offsets_.back() + clip.curves.rows());
  }
}

void PaeDataset::fill(const long long* indices, int count, float* out) const {
  for (int i = 0; i < count; ++i) {
    // The clip holding window indices[i]: the last offset not above it.
    const auto found = std::upper_bound(offsets_.begin(), offsets_.end(), indices[i]);
    const size_t clip = static_cast<size_t>(found - offsets_.begin()) - 1;
    const int frame = static_cast<int>(indices[i] - offsets_[clip]);
    copy_pae_window(clips_[clip]->curves, frame, samples_, out + i * window_size());
  }
}

std::string PaeDataset::fingerprint() const {
  std::uint64_t hash = fnv1a(fmt::format("{} {}", num_joints_, samples_));
  for (const PaeClip* clip : clips_) {
    // File names, not full paths: the same data moved elsewhere is still the same data.
    hash = fnv1a(fmt::format("{} {} {}", std::filesystem::path(clip->path).filename().string(),
                             clip->mirrored ? 1 : 0, clip->curves.rows()),
                 hash);
  }
  return fmt::format("{} clips, {} windows, {} joints, T {}, hash {:016x}", clips_.size(),
                     num_windows(), num_joints_, samples_, hash);
}

}  // namespace mib::train
