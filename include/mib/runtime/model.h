// The runtime model: everything needed to in-between a character with a trained network, as
// read from and written to one `model.mib` file (docs/model_format.md).
//
// The runtime library (mib_runtime) depends on Eigen and mib_core only, so a game engine can embed
// it; it never throws. Training (mib_train) fills a RuntimeModel from its LibTorch network and
// writes it with write_model(); the runtime reads it with read_model() and runs it with
// MoeNetwork (moe_network.h).
//
// The network (reference-system.md section 5.1): x~ = (x - input_mean) / input_std;
//   gating:  g = softmax(G3 elu(G2 elu(G1 x~[gating_inputs] + c1) + c2) + c3), E weights
//   main:    h1 = elu(sum_e g_e (W1_e x~[main_inputs] + b1_e))
//            h2 = elu(sum_e g_e (W2_e h1 + b2_e))
//            y~ = sum_e g_e (W3_e h2 + b3_e)
//   y = y~ * output_std + output_mean.
// With one expert and no gating inputs (the "no phases" ablation's plain network) g = (1).
#ifndef MIB_RUNTIME_MODEL_H_
#define MIB_RUNTIME_MODEL_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mib/core/feature_layout.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"

namespace mib {

inline constexpr uint32_t kModelFormatVersion = 1;

// How the weights are stored in the file (the runtime computes in float32 either way).
enum class WeightPrecision { kFloat32, kFloat16, kBFloat16 };

// A dense layer: out = weight * in + bias, weight is out x in (row-major in the file).
struct DenseLayer {
  Eigen::MatrixXf weight;
  Eigen::VectorXf bias;
};

// One layer of the main network: one DenseLayer per expert, all of the same shape.
struct ExpertLayer {
  std::vector<DenseLayer> experts;
};

struct MoeWeights {
  // Indices into the normalised input x~ read by the gating network (the phase block) and by the
  // main network (everything else), each in increasing order.
  std::vector<int> gating_inputs;
  std::vector<int> main_inputs;
  std::vector<DenseLayer> gating;  // 3 layers (hidden, hidden, experts); empty with 1 expert
  std::vector<ExpertLayer> main;   // 3 layers (hidden, hidden, output)
  Eigen::VectorXf input_mean, input_std;    // input size
  Eigen::VectorXf output_mean, output_std;  // output size

  int experts() const { return main.empty() ? 0 : static_cast<int>(main[0].experts.size()); }
};

struct RuntimeModel {
  // The character: the skeleton the model was trained on (joint names, parents, rest offsets,
  // end sites, channel layout) and its profile (root and facing bones, contacts, mirror pairs,
  // unit scale, frame rate).
  Skeleton skeleton;
  SkeletonProfile profile;
  // The feature layout and the names that give its blocks meaning.
  FeatureDims dims;
  std::vector<std::string> bones;         // posture bone names (J), in layout order
  std::vector<int> bone_joints;           // their skeleton joint indices
  std::vector<std::string> contacts;      // contact sensor names (C)
  std::vector<std::string> style_labels;  // S style names
  MoeWeights weights;
  WeightPrecision precision = WeightPrecision::kFloat32;  // as stored in the file
  // Training metadata as a JSON object (data, seed, epochs, losses, commit): kept as text so that
  // the runtime needs no JSON library; tools parse it.
  std::string metadata_json = "{}";
};

// Checks that the parts of a model agree: sizes of every layer and statistic against the layout,
// bones against the skeleton. Empty when consistent, otherwise a message naming the first problem.
std::string validate_model(const RuntimeModel& model);

// Reads a model file. False with `*error` = "PATH: what is wrong" for a missing or unreadable
// file, a wrong magic, an unsupported version, a truncated file, a checksum mismatch or an
// inconsistent model. Weights stored in 16 bits are widened to float32.
bool read_model(const std::string& path, RuntimeModel* model, std::string* error);

// Writes `model` with its weights stored in `precision` to "<path>.partial-<pid>" and renames it
// into place, so an existing file is only replaced by a complete one. False with `*error` on
// failure (nothing is left behind).
bool write_model(const std::string& path, const RuntimeModel& model, WeightPrecision precision,
                 std::string* error);

// Rounds every weight (not the statistics) of `model` to what `precision` stores, so that a model
// in memory computes exactly what the same model read back from a file would.
void round_weights(WeightPrecision precision, RuntimeModel* model);

}  // namespace mib

#endif  // MIB_RUNTIME_MODEL_H_
