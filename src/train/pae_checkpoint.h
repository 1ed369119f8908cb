// The PAE checkpoint file: a LibTorch archive (zip) holding a tagged, versioned header, the
// network's parameters and batch-norm statistics under "model", and, for resuming, the optimiser's
// state under "optimizer".
//
// Header keys: "mib_format" = "mib-pae", "mib_format_version" = 1, "options" (JSON, see
// pae_options.h), "num_joints", "fps", "profile" (JSON, may be empty), "epochs_done",
// "data_fingerprint", "loss_history" (a float64 tensor, one mean loss per epoch).
#ifndef MIB_SRC_TRAIN_PAE_CHECKPOINT_H_
#define MIB_SRC_TRAIN_PAE_CHECKPOINT_H_

#include <torch/serialize/archive.h>

#include <string>
#include <vector>

#include "adamw_restarts.h"
#include "mib/train/pae_options.h"
#include "pae_network.h"

namespace mib::train {

struct PaeCheckpointHeader {
  PaeOptions options;
  int num_joints = 0;
  double fps = 0.0;
  std::string profile_json;
  int epochs_done = 0;
  std::string data_fingerprint;
  std::vector<double> loss_history;
};

// Writes the checkpoint through a temporary file and a rename; `optimizer` may be null.
void write_pae_checkpoint(const std::string& path, const PaeCheckpointHeader& header,
                          const PaeNetwork& network, const AdamWRestarts* optimizer);

// Opens `path` and reads its header. Throws mib::Error when the file cannot be read, is not a
// LibTorch archive, or is not a PAE checkpoint of a version this build reads.
class PaeCheckpointReader {
 public:
  explicit PaeCheckpointReader(const std::string& path);
  const PaeCheckpointHeader& header() const { return header_; }
  // Load the weights / the optimiser state into objects built for this header's shape; throw
  // mib::Error when they do not match.
  void load_network(PaeNetwork& network);
  void load_optimizer(AdamWRestarts& optimizer);

 private:
  std::string path_;
  torch::serialize::InputArchive archive_;
  PaeCheckpointHeader header_;
};

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_PAE_CHECKPOINT_H_
