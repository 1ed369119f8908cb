#include "mib/eval/baselines.h"

#include <cmath>

#include "mib/core/pose_interpolation.h"
#include "mib/offline/error.h"

namespace mib::eval {
namespace {

void check_request(const InBetweenRequest& request) {
  if (request.context.empty() || request.target == nullptr || request.length < 0) {
    throw Error("in-betweening request needs a context frame, a target and a length >= 0");
  }
}

}  // namespace

void ZeroVelocityBaseline::in_between(const InBetweenBatch& batch,
                                      std::vector<InBetweenAnswer>* out) {
  out->resize(batch.requests.size());
  for (size_t i = 0; i < batch.requests.size(); ++i) {
    const InBetweenRequest& request = batch.requests[i];
    check_request(request);
    (*out)[i].poses.assign(static_cast<size_t>(request.length), request.context.back());
    (*out)[i].arrival = request.context.back();
  }
}

void InterpolationBaseline::in_between(const InBetweenBatch& batch,
                                       std::vector<InBetweenAnswer>* out) {
  out->resize(batch.requests.size());
  for (size_t i = 0; i < batch.requests.size(); ++i) {
    const InBetweenRequest& request = batch.requests[i];
    check_request(request);
    const Pose& start = request.context.back();
    const Pose& end = *request.target;
    (*out)[i].arrival = end;
    std::vector<Pose>& poses = (*out)[i].poses;
    poses.assign(static_cast<size_t>(request.length), start);
    for (int k = 1; k <= request.length; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(request.length + 1);
      poses[static_cast<size_t>(k - 1)] = interpolate_pose(start, end, t);
    }
  }
}

std::vector<std::string> baseline_names() { return {"interp", "zerovel"}; }

std::unique_ptr<InBetweener> make_baseline(const std::string& name) {
  if (name == "interp") return std::make_unique<InterpolationBaseline>();
  if (name == "zerovel") return std::make_unique<ZeroVelocityBaseline>();
  throw Error("unknown baseline '" + name + "' (expected interp or zerovel)");
}

}  // namespace mib::eval
