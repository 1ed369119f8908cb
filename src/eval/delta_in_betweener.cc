#include "mib/eval/delta_in_betweener.h"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "mib/core/mirror.h"
#include "mib/eval/quaternion_signs.h"
#include "mib/offline/error.h"
#include "mib/runtime/delta_mirror_average.h"

namespace mib::eval {

DeltaInBetweener::DeltaInBetweener(const std::string& path, const std::string& name,
                                   bool mirror_average)
    : path_(path), mirror_average_(mirror_average) {
  DeltaModel model;
  std::string error;
  if (!read_delta_model(path, &model, &error)) throw Error(error);
  interpolator_ = std::make_unique<DeltaInterpolator>(std::move(model));
  const std::string base = name.empty() ? std::filesystem::path(path).stem().string() : name;
  name_ = base + "-delta" + (mirror_average ? "-mirrored" : "");
  display_name_ = base + (mirror_average ? " (residual interpolation, mirror-averaged)"
                                         : " (residual interpolation)");
}

void DeltaInBetweener::in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) {
  const DeltaModel& model = interpolator_->model();
  if (batch.skeleton != nullptr) {
    if (std::string e = delta_skeleton_mismatch(model, *batch.skeleton); !e.empty()) {
      throw Error(path_ + ": not trained for this skeleton: " + e);
    }
  }
  std::optional<DeltaMirrorAverage> mirror;
  if (mirror_average_) {
    if (batch.skeleton == nullptr) throw Error(path_ + ": mirror averaging needs the skeleton");
    MirrorMap map = mirror_map_from_names(*batch.skeleton);
    if (mirror_pairs(*batch.skeleton, map).empty()) {
      throw Error(path_ +
                  ": mirror averaging: no left/right joint pairs in the skeleton's joint names");
    }
    mirror.emplace(*interpolator_, *batch.skeleton, std::move(map));
  }
  std::vector<DeltaRequest> requests;
  requests.reserve(batch.requests.size());
  for (const InBetweenRequest& request : batch.requests) {
    DeltaRequest delta{request.context, request.target, request.length};
    if (std::string e = interpolator_->check(delta); !e.empty()) throw Error(path_ + ": " + e);
    requests.push_back(delta);
  }
  out->resize(requests.size());
  // Chunks keep the activations small (a few MB) whatever the batch.
  constexpr size_t kChunk = 256;
  for (size_t first = 0; first < requests.size(); first += kChunk) {
    const size_t count = std::min(kChunk, requests.size() - first);
    const std::span<const DeltaRequest> chunk(requests.data() + first, count);
    std::vector<std::vector<Pose>> poses =
        mirror ? mirror->in_between(chunk) : interpolator_->in_between(chunk);
    for (size_t i = 0; i < count; ++i) {
      const DeltaRequest& request = requests[first + i];
      choose_quaternion_signs(model.parents, request.context.back(), poses[i], *request.target);
      (*out)[first + i].poses = std::move(poses[i]);
      (*out)[first + i].arrival = *request.target;
    }
  }
}

}  // namespace mib::eval
