// A learned residual interpolation model (runtime/delta_model.h) as an evaluation method: each
// request's last context poses, key and length go to the network in one batch; the arrival is
// the key itself (the correction is zero there by construction, as for interpolation).
#ifndef MIB_EVAL_DELTA_IN_BETWEENER_H_
#define MIB_EVAL_DELTA_IN_BETWEENER_H_

#include <memory>
#include <string>
#include <vector>

#include "mib/eval/in_betweener.h"
#include "mib/runtime/delta_model.h"

namespace mib::eval {

class DeltaInBetweener : public InBetweener {
 public:
  // Throws mib::Error when the file cannot be read. The method is "<name>-delta" in JSON and
  // "<name> (residual interpolation)" in reports (apart from a phase-gated model of the same
  // name); an empty `name` is the file's stem.
  explicit DeltaInBetweener(const std::string& path, const std::string& name = {});

  std::string name() const override { return name_; }
  std::string display_name() const override { return display_name_; }
  // Throws mib::Error naming the model file for a skeleton it was not trained on, too little
  // context or a gap length outside the ones it was trained on.
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override;

 private:
  std::string path_;
  std::unique_ptr<DeltaInterpolator> interpolator_;
  std::string name_, display_name_;
};

}  // namespace mib::eval

#endif  // MIB_EVAL_DELTA_IN_BETWEENER_H_
