// The controller's time series around "now": root transforms, root velocities and styles over
// +-1 s, phases over +-1 s and contacts over the past second, one sample per frame.
//
// With f frames per second and s = round(f / 6) samples per key, the series has 12 s + 1 samples
// and the pivot (now) at 6 s; feature key k (0..12) is sample k s. Past samples hold what
// happened, future samples what the network last predicted, with the samples between keys
// interpolated (reference-system.md section 6.2). Sized once; every update allocates nothing.
#ifndef MIB_RUNTIME_CONTROL_SERIES_H_
#define MIB_RUNTIME_CONTROL_SERIES_H_

#include <span>
#include <vector>

#include "mib/core/character_root.h"
#include "mib/core/feature_layout.h"
#include "mib/core/phase_series.h"
#include "mib/core/types.h"

namespace mib {

class ControlSeries {
 public:
  ControlSeries() = default;
  ControlSeries(const FeatureDims& dims, double fps);

  int samples() const { return static_cast<int>(roots_.size()); }
  int samples_per_key() const { return per_key_; }
  int pivot() const { return pivot_; }
  int key_sample(int key) const { return key * per_key_; }
  double sample_time(int sample) const { return (sample - pivot_) / fps_; }

  RootTransform& root(int sample) { return roots_[sample]; }
  const RootTransform& root(int sample) const { return roots_[sample]; }
  Vec3& velocity(int sample) { return velocities_[sample]; }
  const Vec3& velocity(int sample) const { return velocities_[sample]; }
  std::span<float> style(int sample) {
    return {styles_.data() + sample * styles_per_, span_size(styles_per_)};
  }
  std::span<const float> style(int sample) const {
    return {styles_.data() + sample * styles_per_, span_size(styles_per_)};
  }
  PhaseSample& phase(int sample, int channel) { return phases_[sample * channels_ + channel]; }
  const PhaseSample& phase(int sample, int channel) const {
    return phases_[sample * channels_ + channel];
  }
  // Contacts exist for samples 0..pivot (past and now).
  std::span<float> contacts(int sample) {
    return {contacts_.data() + sample * contacts_per_, span_size(contacts_per_)};
  }
  std::span<const float> contacts(int sample) const {
    return {contacts_.data() + sample * contacts_per_, span_size(contacts_per_)};
  }

  // Fills every sample with one state (a character standing still): phases with zero amplitude
  // and frequency, so the network bootstraps them (as the reference does).
  void fill(const RootTransform& root, std::span<const float> style,
            std::span<const float> contacts);

  // Gives the samples before `first` the phases of a periodic motion that was at `first`'s phases:
  // the same amplitudes and frequencies, each phase turned back by frequency x time.
  void extrapolate_past_phases(int first);
  // Moves roots, velocities and styles one sample into the past; the last sample is kept.
  void shift_trajectory();
  // Moves past phases (samples 0..pivot) and contacts one sample into the past.
  void shift_phases_and_contacts();

  // Fills the samples between future keys 6..12 from the keys: positions and velocities lerped,
  // directions lerped and normalised, styles lerped; phases advanced forward toward the next key
  // by the fraction of the way, amplitudes and frequencies lerped.
  void interpolate_future_keys();

  // The 13 keys as the encoders read them.
  void keys(Trajectory* out, std::span<float> styles) const;
  void key_contacts(std::span<float> out) const;      // keys 0..6 x C
  void key_phases(std::span<PhaseSample> out) const;  // keys 0..12 x P

 private:
  static size_t span_size(int n) { return static_cast<size_t>(n); }

  double fps_ = 30.0;
  int per_key_ = 5;
  int pivot_ = 30;
  int styles_per_ = 0;
  int channels_ = 0;
  int contacts_per_ = 0;
  std::vector<RootTransform> roots_;
  std::vector<Vec3> velocities_;
  std::vector<float> styles_;
  std::vector<PhaseSample> phases_;
  std::vector<float> contacts_;
};

}  // namespace mib

#endif  // MIB_RUNTIME_CONTROL_SERIES_H_
