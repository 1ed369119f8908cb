#include "mib/eval/delta_in_betweener.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "mib/offline/error.h"

namespace mib::eval {

DeltaInBetweener::DeltaInBetweener(const std::string& path, const std::string& name) : path_(path) {
  DeltaModel model;
  std::string error;
  if (!read_delta_model(path, &model, &error)) throw Error(error);
  interpolator_ = std::make_unique<DeltaInterpolator>(std::move(model));
  const std::string base = name.empty() ? std::filesystem::path(path).stem().string() : name;
  name_ = base + "-delta";
  display_name_ = base + " (residual interpolation)";
}

void DeltaInBetweener::in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) {
  const DeltaModel& model = interpolator_->model();
  if (batch.skeleton != nullptr) {
    if (std::string e = delta_skeleton_mismatch(model, *batch.skeleton); !e.empty()) {
      throw Error(path_ + ": not trained for this skeleton: " + e);
    }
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
    std::vector<std::vector<Pose>> poses =
        interpolator_->in_between(std::span<const DeltaRequest>(requests.data() + first, count));
    for (size_t i = 0; i < count; ++i) {
      (*out)[first + i].poses = std::move(poses[i]);
      (*out)[first + i].arrival = *requests[first + i].target;
    }
  }
}

}  // namespace mib::eval
