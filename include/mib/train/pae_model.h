// A trained Periodic Autoencoder, for extracting per-frame phases from motion.
//
// A model is loaded from a checkpoint that `PaeTrainer` wrote (the same file holds the optimiser
// state for resuming; inference ignores it). The file records the options, the skeleton's joint
// count, the frame rate and the profile the model was trained with, so extraction can rebuild the
// same input. The network runs on LibTorch's CPU backend with its current thread count; a model is
// not safe to use from several threads at once.
#ifndef MIB_TRAIN_PAE_MODEL_H_
#define MIB_TRAIN_PAE_MODEL_H_

#include <Eigen/Core>
#include <memory>
#include <string>

#include "mib/core/phase_series.h"
#include "mib/train/pae_options.h"

namespace mib::train {

class PaeModel {
 public:
  // Throws mib::Error when the file cannot be read or is not a PAE checkpoint.
  static PaeModel load(const std::string& path);

  PaeModel(PaeModel&&) noexcept;
  PaeModel& operator=(PaeModel&&) noexcept;
  ~PaeModel();

  const PaeOptions& options() const;
  int num_joints() const;
  double fps() const;
  int window_samples() const;  // T
  int epochs_trained() const;
  // The skeleton profile used for training, as JSON (profile_io.h); empty if none was recorded.
  const std::string& profile_json() const;

  // Phases of every frame of `curves` (frames x 3J, as pae_input_curves gives them): the network
  // runs on the window centred at each frame (clamped at the ends), batch norm in inference mode,
  // and row f of the result holds the phase (wrapped into [0, 1)), frequency, amplitude and
  // offset of frame f's window. Throws mib::Error when the curves do not have 3J columns.
  PhaseSeries extract(const Eigen::MatrixXf& curves) const;

  struct Impl;  // the network and its description; defined in the training sources

 private:
  explicit PaeModel(std::shared_ptr<Impl> impl);
  friend class PaeTrainer;
  std::shared_ptr<Impl> impl_;
};

}  // namespace mib::train

#endif  // MIB_TRAIN_PAE_MODEL_H_
