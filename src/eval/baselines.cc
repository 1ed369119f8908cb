#include "mib/eval/baselines.h"

#include <cmath>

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

Quat reference_slerp(const Quat& a, const Quat& b, double t) {
  double dot = a.dot(b);
  Eigen::Vector4d end = b.coeffs();
  if (dot < 0.0) {
    dot = -dot;
    end = -end;
  }
  double w0 = 1.0 - t;
  double w1 = t;
  if (1.0 - dot >= 0.01) {
    const double omega = std::acos(dot);
    const double sin_omega = std::sin(omega);
    w0 = std::sin((1.0 - t) * omega) / sin_omega;
    w1 = std::sin(t * omega) / sin_omega;
  }
  Quat result;
  result.coeffs() = w0 * a.coeffs() + w1 * end;
  return result.normalized();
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
      Pose& pose = poses[static_cast<size_t>(k - 1)];
      for (size_t j = 0; j < start.rotations.size(); ++j) {
        pose.rotations[j] = reference_slerp(start.rotations[j], end.rotations[j], t);
        pose.translations[j] =
            start.translations[j] + t * (end.translations[j] - start.translations[j]);
      }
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
