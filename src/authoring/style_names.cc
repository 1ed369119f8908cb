#include "mib/authoring/style_names.h"

#include <fmt/core.h>

#include "mib/offline/error.h"

namespace mib {

std::vector<float> resolve_style_weights(const RuntimeModel& model,
                                         const std::vector<std::pair<std::string, double>>& named,
                                         const std::string& where) {
  if (named.empty()) return {};
  if (model.style_labels.empty()) {
    throw Error(fmt::format("{}: the model has no style labels (trained without --styles)", where));
  }
  std::vector<float> weights(model.style_labels.size(), 0.0f);
  double total = 0.0;
  for (const auto& [name, weight] : named) {
    int index = -1;
    std::vector<std::string> matches;
    for (size_t s = 0; s < model.style_labels.size(); ++s) {
      const std::string& label = model.style_labels[s];
      if (label == name) {
        index = static_cast<int>(s);
        matches = {label};
        break;
      }
      if (label.size() > name.size() + 1 &&
          label.compare(label.size() - name.size(), name.size(), name) == 0 &&
          label[label.size() - name.size() - 1] == '_') {
        matches.push_back(label);
        index = static_cast<int>(s);
      }
    }
    if (matches.size() != 1) {
      std::string list;
      for (const std::string& l : (matches.empty() ? model.style_labels : matches)) {
        list += (list.empty() ? "" : ", ") + l;
      }
      throw Error(fmt::format("{}: {} style \"{}\" (the model's styles{}: {})", where,
                              matches.empty() ? "unknown" : "ambiguous", name,
                              matches.empty() ? "" : " it matches", list));
    }
    weights[static_cast<size_t>(index)] += static_cast<float>(weight);
    total += weight;
  }
  if (!(total > 0.0)) throw Error(fmt::format("{}: style weights sum to 0", where));
  for (float& w : weights) w = static_cast<float>(w / total);
  return weights;
}

}  // namespace mib
