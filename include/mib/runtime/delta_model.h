// The learned residual interpolation: a network that, given the last poses before a gap, the key
// after it and the gap's length, corrects the benchmark's interpolation of the gap (the idea of
// the Delta-Interpolator, Oreshkin et al. 2022, in mib's own form: core/delta_window.h).
//
// It is a second in-betweener beside the phase-gated controller: it cannot step a character or
// follow a path and it needs context poses, but for gaps of the lengths it was trained on (the
// model says which) it is far more accurate than the autoregressive network trained on these
// machines, and it runs a window in one pass. `mib eval --delta-model` scores it; `mib
// train-delta` trains it.
//
// A network is a stack of dense layers with ELU between them, on the input normalised by its mean
// and standard deviation; its last layer's output times `output_scale` is the correction. A model
// holds one network or an ensemble of several trained alike (mib combine-delta), whose corrections
// are averaged. The file ("MIBDELTA", docs/model_format.md) is little-endian, float32 (the layer
// weights optionally 16-bit or int8), with a CRC-32 trailer. Depends on Eigen only.
#ifndef MIB_RUNTIME_DELTA_MODEL_H_
#define MIB_RUNTIME_DELTA_MODEL_H_

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "mib/core/delta_window.h"
#include "mib/core/pose.h"
#include "mib/core/skeleton.h"
#include "mib/runtime/model.h"

namespace mib {

struct DeltaNetwork {
  Eigen::VectorXf input_mean, input_std;  // shape.input_size()
  std::vector<DenseLayer> layers;         // ELU after every layer but the last
  Eigen::VectorXf output_scale;           // shape.output_size()
};

struct DeltaModel {
  DeltaWindowShape shape;
  std::vector<std::string> joint_names;  // the skeleton it was trained on, in joint order
  std::vector<int> parents;
  // One network, or an ensemble (1..16) whose corrections are averaged.
  std::vector<DeltaNetwork> networks;
  // How the file stores the layer weights (biases, normalisation and scales stay float32):
  // float32, float16 or bfloat16 (half the size), or int8 with one range per row for every layer
  // but the first, which stays float16 (about a third; docs/model_format.md's rule, shared with
  // the phase-gated models). Reading widens them to float32, so a model read from such a file is
  // what was written after its weights were rounded once (round_delta_weights).
  WeightPrecision weight_precision = WeightPrecision::kFloat32;
  std::string metadata_json;  // how it was trained (free-form JSON)
};

// Empty when the sizes agree and every number is finite (standard deviations positive), else the
// first thing that does not.
std::string validate_delta_model(const DeltaModel& model);

// The ensemble of `members` (at least one; 16 networks at most): their networks in order, in one
// model. False with *error set when they are not for the same window shape and skeleton. The
// metadata is {"ensemble": [each member's metadata]}. The weight precision is the members'
// when they all share one, else float32 (which holds every member's rounded weights exactly).
bool combine_delta_models(const std::vector<DeltaModel>& members, DeltaModel* out,
                          std::string* error);

// Every layer weight as `precision` stores it, and weight_precision set to it: what writing
// and reading back would give.
void round_delta_weights(WeightPrecision precision, DeltaModel* model);

// False with "<path>: <what>" in *error for a file that is missing, not a delta model, corrupt
// (checksum) or inconsistent.
bool read_delta_model(const std::string& path, DeltaModel* model, std::string* error);
bool parse_delta_model(const uint8_t* data, size_t size, const std::string& name, DeltaModel* model,
                       std::string* error);
// Through a partial file renamed over `path`, so an old model survives a failed write.
bool write_delta_model(const std::string& path, const DeltaModel& model, std::string* error);
std::vector<uint8_t> serialize_delta_model(const DeltaModel& model);

// Empty when `skeleton` has the model's joints (names and parents, in order), else what differs.
std::string delta_skeleton_mismatch(const DeltaModel& model, const Skeleton& skeleton);

// One gap to fill: at least shape.context_frames poses before it, the key, its length.
struct DeltaRequest {
  std::span<const Pose> context;
  const Pose* target = nullptr;
  int length = 0;
};

// Runs the networks (an ensemble: each once, their corrections averaged). Thread-safe (const); a
// batch runs as one matrix product per layer.
class DeltaInterpolator {
 public:
  explicit DeltaInterpolator(DeltaModel model);

  const DeltaModel& model() const { return model_; }
  // Empty when the request can be served (enough context, the key, a length within what the
  // model was trained on, poses of the model's joint count), else why not.
  std::string check(const DeltaRequest& request) const;
  // The gap's poses of each request (frames 1..length); throws std::invalid_argument with
  // check()'s message for a request it cannot serve.
  std::vector<std::vector<Pose>> in_between(std::span<const DeltaRequest> requests) const;

 private:
  DeltaModel model_;
};

}  // namespace mib

#endif  // MIB_RUNTIME_DELTA_MODEL_H_
