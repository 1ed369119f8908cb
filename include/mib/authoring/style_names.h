// Style weights from the names a user writes: a model's exact label ("dataset-1_happy") or a
// suffix that names one label ("happy").
#ifndef MIB_AUTHORING_STYLE_NAMES_H_
#define MIB_AUTHORING_STYLE_NAMES_H_

#include <string>
#include <utility>
#include <vector>

#include "mib/runtime/model.h"

namespace mib {

// One weight per model style label, normalised to sum 1; empty when `named` is empty (keep the
// style). Throws Error starting with `where` for a model without styles, an unknown or ambiguous
// name, or weights summing to 0.
std::vector<float> resolve_style_weights(const RuntimeModel& model,
                                         const std::vector<std::pair<std::string, double>>& named,
                                         const std::string& where);

}  // namespace mib

#endif  // MIB_AUTHORING_STYLE_NAMES_H_
