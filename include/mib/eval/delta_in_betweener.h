// A learned residual interpolation model (runtime/delta_model.h) as an evaluation method: each
// request's last context poses, key and length go to the network in one batch; the arrival is
// the key itself (the correction is zero there by construction, as for interpolation). With
// mirror averaging (runtime/delta_mirror_average.h) each window is also in-betweened mirrored
// left to right, and the two answers averaged.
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
  // name); an empty `name` is the file's stem. `mirror_average` adds "-mirrored" to the name
  // and ", mirror-averaged" to the display name.
  explicit DeltaInBetweener(const std::string& path, const std::string& name = {},
                            bool mirror_average = false);

  std::string name() const override { return name_; }
  std::string display_name() const override { return display_name_; }
  // Throws mib::Error naming the model file for a skeleton it was not trained on, too little
  // context or a gap length outside the ones it was trained on; with mirror averaging, also
  // for a skeleton without left/right joint pairs in its names (core/mirror.h).
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override;

 private:
  std::string path_;
  std::unique_ptr<DeltaInterpolator> interpolator_;
  bool mirror_average_ = false;
  std::string name_, display_name_;
};

}  // namespace mib::eval

#endif  // MIB_EVAL_DELTA_IN_BETWEENER_H_
