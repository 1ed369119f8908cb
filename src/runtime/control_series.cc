#include "mib/runtime/control_series.h"

#include <algorithm>
#include <cmath>

namespace mib {

ControlSeries::ControlSeries(const FeatureDims& dims, double fps)
    : fps_(fps),
      per_key_(std::max(1, static_cast<int>(std::lround(fps / 6.0)))),
      styles_per_(dims.styles),
      channels_(dims.phase_channels),
      contacts_per_(dims.contacts) {
  pivot_ = kTrajectoryPivot * per_key_;
  const int n = 2 * pivot_ + 1;
  roots_.resize(static_cast<size_t>(n));
  velocities_.assign(static_cast<size_t>(n), Vec3::Zero());
  styles_.assign(static_cast<size_t>(n * styles_per_), 0.0f);
  phases_.assign(static_cast<size_t>(n * channels_), PhaseSample{});
  contacts_.assign(static_cast<size_t>((pivot_ + 1) * contacts_per_), 0.0f);
}

void ControlSeries::fill(const RootTransform& root, std::span<const float> style,
                         std::span<const float> contacts) {
  for (int i = 0; i < samples(); ++i) {
    roots_[static_cast<size_t>(i)] = root;
    velocities_[static_cast<size_t>(i)].setZero();
    std::span<float> s = this->style(i);
    for (size_t k = 0; k < s.size(); ++k) s[k] = k < style.size() ? style[k] : 0.0f;
  }
  std::fill(phases_.begin(), phases_.end(), PhaseSample{});
  for (int i = 0; i <= pivot_; ++i) {
    std::span<float> c = this->contacts(i);
    for (size_t k = 0; k < c.size(); ++k) c[k] = k < contacts.size() ? contacts[k] : 0.0f;
  }
}

void ControlSeries::extrapolate_past_phases(int first) {
  for (int c = 0; c < channels_; ++c) {
    const PhaseSample from = phase(first, c);
    for (int i = 0; i < first; ++i) {
      PhaseSample& p = phase(i, c);
      p = from;
      p.phase = wrap_phase(static_cast<double>(from.phase) -
                           static_cast<double>(from.frequency) * (first - i) / fps_);
    }
  }
}

void ControlSeries::shift_trajectory() {
  std::rotate(roots_.begin(), roots_.begin() + 1, roots_.end());
  roots_.back() = roots_[roots_.size() - 2];
  std::rotate(velocities_.begin(), velocities_.begin() + 1, velocities_.end());
  velocities_.back() = velocities_[velocities_.size() - 2];
  if (styles_per_ > 0) {
    std::rotate(styles_.begin(), styles_.begin() + styles_per_, styles_.end());
    std::copy_n(styles_.end() - 2 * styles_per_, styles_per_, styles_.end() - styles_per_);
  }
}

void ControlSeries::shift_phases_and_contacts() {
  if (channels_ > 0) {
    std::copy(phases_.begin() + channels_, phases_.begin() + (pivot_ + 1) * channels_,
              phases_.begin());
  }
  if (contacts_per_ > 0) {
    std::copy(contacts_.begin() + contacts_per_, contacts_.end(), contacts_.begin());
  }
}

void ControlSeries::interpolate_future_keys() {
  for (int key = kTrajectoryPivot; key < kTrajectoryKeys - 1; ++key) {
    const int a = key_sample(key);
    const int b = key_sample(key + 1);
    for (int i = a + 1; i < b; ++i) {
      const double t = static_cast<double>(i - a) / (b - a);
      const float tf = static_cast<float>(t);
      RootTransform& r = roots_[static_cast<size_t>(i)];
      r.position = (1.0 - t) * roots_[static_cast<size_t>(a)].position +
                   t * roots_[static_cast<size_t>(b)].position;
      Vec3 dir = (1.0 - t) * roots_[static_cast<size_t>(a)].forward() +
                 t * roots_[static_cast<size_t>(b)].forward();
      dir.y() = 0.0;
      if (dir.squaredNorm() > 1e-12) {
        r.rotation = quat_from_yaw(std::atan2(dir.x(), dir.z()));
      } else {
        r.rotation = roots_[static_cast<size_t>(a)].rotation;
      }
      velocities_[static_cast<size_t>(i)] =
          (1.0 - t) * velocities_[static_cast<size_t>(a)] + t * velocities_[static_cast<size_t>(b)];
      for (int s = 0; s < styles_per_; ++s) {
        styles_[static_cast<size_t>(i * styles_per_ + s)] =
            (1.0f - tf) * styles_[static_cast<size_t>(a * styles_per_ + s)] +
            tf * styles_[static_cast<size_t>(b * styles_per_ + s)];
      }
      for (int c = 0; c < channels_; ++c) {
        const PhaseSample& pa = phase(a, c);
        const PhaseSample& pb = phase(b, c);
        // Forward-wrapped difference: phases only advance.
        float forward = pb.phase - pa.phase;
        forward -= std::floor(forward);
        PhaseSample& p = phase(i, c);
        p.phase = wrap_phase(pa.phase + tf * forward);
        p.amplitude = (1.0f - tf) * pa.amplitude + tf * pb.amplitude;
        p.frequency = (1.0f - tf) * pa.frequency + tf * pb.frequency;
      }
    }
  }
}

void ControlSeries::keys(Trajectory* out, std::span<float> styles) const {
  for (int k = 0; k < kTrajectoryKeys; ++k) {
    const int i = key_sample(k);
    TrajectoryKey& key = (*out)[static_cast<size_t>(k)];
    key.position = roots_[static_cast<size_t>(i)].position;
    key.direction = roots_[static_cast<size_t>(i)].forward();
    key.velocity = velocities_[static_cast<size_t>(i)];
    for (int s = 0; s < styles_per_; ++s) {
      styles[static_cast<size_t>(k * styles_per_ + s)] =
          styles_[static_cast<size_t>(i * styles_per_ + s)];
    }
  }
}

void ControlSeries::key_contacts(std::span<float> out) const {
  for (int k = 0; k < kContactKeys; ++k) {
    std::span<const float> c = contacts(key_sample(k));
    std::copy(c.begin(), c.end(), out.begin() + k * contacts_per_);
  }
}

void ControlSeries::key_phases(std::span<PhaseSample> out) const {
  for (int k = 0; k < kFeatureKeys; ++k) {
    for (int c = 0; c < channels_; ++c) {
      out[static_cast<size_t>(k * channels_ + c)] = phase(key_sample(k), c);
    }
  }
}

}  // namespace mib
