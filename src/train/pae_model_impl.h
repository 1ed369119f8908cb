// What a PaeModel holds: the network and the description needed to rebuild its input. Shared by
// PaeModel (inference) and PaeTrainer (which trains the same network in place).
#ifndef MIB_SRC_TRAIN_PAE_MODEL_IMPL_H_
#define MIB_SRC_TRAIN_PAE_MODEL_IMPL_H_

#include <string>

#include "mib/train/pae_model.h"
#include "mib/train/pae_options.h"
#include "pae_network.h"

namespace mib::train {

struct PaeModel::Impl {
  // Builds the network with freshly initialised weights (from LibTorch's global generator).
  Impl(const PaeOptions& options_in, int num_joints_in, double fps_in,
       const std::string& profile_json_in)
      : options(options_in),
        num_joints(num_joints_in),
        fps(fps_in),
        samples(train::window_samples(options_in.window_s, fps_in)),
        profile_json(profile_json_in),
        network(num_joints_in, options_in.channels, samples, options_in.window_s) {}

  PaeOptions options;
  int num_joints;
  double fps;
  int samples;  // T
  std::string profile_json;
  int epochs_done = 0;
  PaeNetwork network;
};

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_PAE_MODEL_IMPL_H_
