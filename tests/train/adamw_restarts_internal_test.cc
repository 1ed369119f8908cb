// The hand-written AdamW against the reference update computed by hand, and its state round trip.
// (An "internal" test: it includes the private LibTorch code of src/train.)
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "adamw_restarts.h"

namespace mib::train {
namespace {

TEST(AdamWRestarts, MatchesTheReferenceUpdate) {
  torch::Tensor p = torch::tensor({1.0f, -2.0f}).requires_grad_(true);
  AdamWRestarts optimizer({p});
  const ScheduleValues values{0.1, 0.01};
  // Two steps with gradients g1 = (0.5, -1), g2 = (1, 2), done by hand in double precision.
  const double g[2][2] = {{0.5, -1.0}, {1.0, 2.0}};
  double expected[2] = {1.0, -2.0};
  double m[2] = {0, 0}, v[2] = {0, 0};
  for (int t = 1; t <= 2; ++t) {
    optimizer.zero_grad();
    (p * torch::tensor({static_cast<float>(g[t - 1][0]), static_cast<float>(g[t - 1][1])}))
        .sum()
        .backward();
    optimizer.step(values);
    const double step = 0.1 * std::sqrt(1.0 - std::pow(0.999, t)) / (1.0 - std::pow(0.9, t));
    for (int i = 0; i < 2; ++i) {
      m[i] = 0.9 * m[i] + 0.1 * g[t - 1][i];
      v[i] = 0.999 * v[i] + 0.001 * g[t - 1][i] * g[t - 1][i];
      expected[i] *= 1.0 - 0.01;  // decoupled decay first, not scaled by the learning rate
      expected[i] -= step * m[i] / (std::sqrt(v[i]) + 1e-8);
    }
  }
  EXPECT_EQ(optimizer.steps(), 2);
  EXPECT_NEAR(p[0].item<double>(), expected[0], 1e-6);
  EXPECT_NEAR(p[1].item<double>(), expected[1], 1e-6);
}

TEST(AdamWRestarts, StateRoundTripsThroughAnArchive) {
  torch::Tensor p = torch::tensor({1.0f, 2.0f, 3.0f}).requires_grad_(true);
  AdamWRestarts optimizer({p});
  (p * p).sum().backward();
  optimizer.step({0.01, 0.0});
  torch::serialize::OutputArchive out;
  optimizer.save(out);
  std::ostringstream bytes;
  out.save_to(bytes);

  torch::Tensor q = p.detach().clone().requires_grad_(true);
  AdamWRestarts restored({q});
  torch::serialize::InputArchive in;
  std::istringstream stream(bytes.str());
  in.load_from(stream);
  restored.load(in);
  EXPECT_EQ(restored.steps(), 1);
  // The next step moves both the same way.
  optimizer.zero_grad();
  (p * p).sum().backward();
  optimizer.step({0.01, 0.001});
  (q * q).sum().backward();
  restored.step({0.01, 0.001});
  EXPECT_TRUE(torch::equal(p, q));

  // State for other parameters is refused.
  torch::Tensor r = torch::zeros({2}).requires_grad_(true);
  AdamWRestarts other({r});
  std::istringstream again(bytes.str());
  torch::serialize::InputArchive in2;
  in2.load_from(again);
  EXPECT_ANY_THROW(other.load(in2));
}

}  // namespace
}  // namespace mib::train
