// Inference of a RuntimeModel's mixture-of-experts network on Eigen (model.h has the equations).
//
// Blends expert outputs rather than weight matrices (the same function; it streams each expert's
// weights once instead of building a blended matrix). All buffers are sized in the constructor:
// predict() allocates nothing, so it can run every frame inside a game loop. One MoeNetwork per
// thread; several may share one RuntimeModel (read-only).
#ifndef MIB_RUNTIME_MOE_NETWORK_H_
#define MIB_RUNTIME_MOE_NETWORK_H_

#include <Eigen/Core>

#include "mib/runtime/model.h"

namespace mib {

struct MoeOptions {
  // Experts whose gate weight is below this are skipped (their share is given to the others in
  // proportion); 0 runs every expert, exactly like training.
  float skip_gate_below = 0.0f;
};

class MoeNetwork {
 public:
  // `model` must outlive the network and pass validate_model().
  explicit MoeNetwork(const RuntimeModel& model, MoeOptions options = {});

  int input_size() const;
  int output_size() const;

  // Raw features in, raw features out (normalisation is inside). `x` has input_size() values,
  // `y` gets output_size(). Allocates nothing.
  void predict(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y);

  // The gate weights of the last predict() (one per expert).
  const Eigen::VectorXf& gate() const { return gate_; }
  // ...
 private:
  const RuntimeModel* model_;
  MoeOptions options_;
  Eigen::VectorXf gate_;
  // scratch buffers (helper: add what you need, sized in the constructor)
};

}  // namespace mib

#endif  // MIB_RUNTIME_MOE_NETWORK_H_
