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
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mib/core/feature_layout.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"

namespace mib {

// The newest format version this build writes and reads; it also reads every older one. A model
// is written in the oldest version that can hold it (version 1 unless it needs version 2's
// fields), so files of older builds' features stay readable by those builds.
inline constexpr uint32_t kModelFormatVersion = 2;

// How the weight matrices are stored in the file: float32, IEEE fp16 or bfloat16 (float16.h), or
// int8: per matrix row, codes in [-127, 127] and the row's largest magnitude m, a weight being
// code * m / 127 (symmetric, no zero point). Biases and normalisation statistics are always
// float32. Reading widens the weights to float32; MoeNetwork can compute from 16-bit or int8
// copies (MoeOptions::weights).
enum class WeightPrecision { kFloat32, kFloat16, kBFloat16, kInt8 };

// "float32", "float16", "bfloat16", "int8"; and back (false for any other name).
const char* precision_name(WeightPrecision precision);
bool precision_from_name(std::string_view name, WeightPrecision* precision);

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
  std::vector<DenseLayer> gating;         // 3 layers (hidden, hidden, experts); empty with 1 expert
  std::vector<ExpertLayer> main;          // 3 layers (hidden, hidden, output)
  Eigen::VectorXf input_mean, input_std;  // input size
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
  // The network's posture output (the next bones in the next root frame) is the change from its
  // posture input (the current bones in the current root frame): the runtime adds X's posture block
  // to Y's. Residual prediction makes one step nearly exact from the start of training, where an
  // absolute prediction regresses toward the mean pose (format version 2).
  bool posture_residual = false;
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
// inconsistent model. Weights stored in 16 or 8 bits are widened to float32.
bool read_model(const std::string& path, RuntimeModel* model, std::string* error);

// read_model() on bytes in memory; `name` stands for the path in messages.
bool parse_model(const uint8_t* data, size_t size, const std::string& name, RuntimeModel* model,
                 std::string* error);

// Writes `model` with its weights stored in `precision` to "<path>.partial-<pid>" and renames it
// into place, so an existing file is only replaced by a complete one. False with `*error` on
// failure (nothing is left behind).
bool write_model(const std::string& path, const RuntimeModel& model, WeightPrecision precision,
                 std::string* error);

// Rounds every weight matrix (gating and main; biases and statistics stay float32, as in the file)
// of `model` to what `precision` stores, so that a model in memory computes exactly what the same
// model read back from a file would: write_model(p) then read_model() gives round_weights(p)'s
// model bit for bit. Sets `model->precision` to `precision`.
void round_weights(WeightPrecision precision, RuntimeModel* model);

// Whether `skeleton` (e.g. the one of a clip a user wants to in-between) is the model's character:
// the same joints in the same order, with the same names and parents, and rest offsets that differ
// by at most `relative_tolerance` times the size of the model's skeleton (the largest distance of
// a rest-pose joint from the joint that places it; both skeletons in the same units). Offsets that
// only place the character are not compared: the root's, those of joints with translation channels
// and those of the profile's root bone and its ancestors. End sites and channel layouts are not
// compared. Empty when it matches, otherwise a message naming the first difference.
std::string skeleton_mismatch(const RuntimeModel& model, const Skeleton& skeleton,
                              double relative_tolerance = 1e-3);

}  // namespace mib

#endif  // MIB_RUNTIME_MODEL_H_
