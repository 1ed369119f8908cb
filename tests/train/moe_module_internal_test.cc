// The LibTorch mixture-of-experts module against the reference's formulation: blending the
// experts' outputs (what the module computes) equals blending their weights per sample
// (W = sum_e g_e W_e, reference-system.md section 5.1), and its initialisation bounds.
// (An "internal" test: it includes the private LibTorch code of src/train.)
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "moe_module.h"

namespace mib::train {
namespace {

MoeModule small_module(std::uint64_t seed) {
  MoeShape shape;
  shape.input_size = 12;
  shape.output_size = 5;
  for (int i = 0; i < 12; ++i)
    (i >= 3 && i < 7 ? shape.gating_inputs : shape.main_inputs).push_back(i);
  shape.experts = 3;
  shape.hidden = 6;
  shape.gating_hidden = 4;
  shape.dropout = 0.3;
  std::vector<float> in_mean(12), in_std(12), out_mean(5), out_std(5);
  for (int i = 0; i < 12; ++i) {
    in_mean[i] = 0.1f * static_cast<float>(i);
    in_std[i] = 1.0f + 0.05f * static_cast<float>(i);
  }
  for (int i = 0; i < 5; ++i) {
    out_mean[i] = -0.2f * static_cast<float>(i);
    out_std[i] = 2.0f;
  }
  MoeModule module(shape, in_mean, in_std, out_mean, out_std, seed);
  // Non-zero biases, so that their blending is checked too.
  const torch::NoGradGuard no_grad;
  for (const torch::Tensor& b : module->main_biases()) b.uniform_(-0.5, 0.5);
  for (const torch::Tensor& b : module->gating_biases()) b.uniform_(-0.5, 0.5);
  for (const torch::Tensor& w : module->main_weights()) w.mul_(50.0);  // far from linear
  return module;
}

TEST(MoeModule, BlendingOutputsEqualsBlendingWeightsPerSample) {
  MoeModule module = small_module(3);
  module->eval();
  const torch::NoGradGuard no_grad;
  torch::manual_seed(4);
  const torch::Tensor x = torch::randn({7, 12}).to(torch::kFloat64).to(torch::kFloat32);
  const torch::Tensor y = module->forward(x);
  const torch::Tensor gate = module->gate(x);
  ASSERT_EQ(y.size(0), 7);
  ASSERT_EQ(y.size(1), 5);
  EXPECT_TRUE(torch::allclose(gate.sum(1), torch::ones({7}), 1e-6, 1e-6));
  EXPECT_GT((std::get<0>(gate.max(1)) - std::get<0>(gate.min(1))).min().item<double>(), 0.0);

  std::vector<int64_t> main_index;
  for (int i : module->shape().main_inputs) main_index.push_back(i);
  const torch::Tensor xn = (x - module->input_mean()) / module->input_std();
  for (int64_t s = 0; s < 7; ++s) {
    torch::Tensor h = xn[s].index_select(0, torch::tensor(main_index)).to(torch::kFloat64);
    const torch::Tensor g = gate[s].to(torch::kFloat64);
    for (size_t l = 0; l < 3; ++l) {
      const torch::Tensor w = module->main_weights()[l].to(torch::kFloat64);
      const torch::Tensor b = module->main_biases()[l].to(torch::kFloat64);
      torch::Tensor blended_w = torch::zeros_like(w[0]), blended_b = torch::zeros_like(b[0]);
      for (int64_t e = 0; e < 3; ++e) {
        blended_w += g[e] * w[e];
        blended_b += g[e] * b[e];
      }
      h = torch::mv(blended_w, h) + blended_b;
      if (l < 2) h = torch::elu(h);
    }
    EXPECT_TRUE(torch::allclose(y[s].to(torch::kFloat64), h, 1e-4, 1e-5)) << "sample " << s << "\n"
                                                                          << y[s] << "\n"
                                                                          << h;
  }
}

TEST(MoeModule, InitialisesWithTheProductOfTheFans) {
  const MoeModule module = small_module(5);
  MoeModule fresh(module->shape(), std::vector<float>(12, 0.0f), std::vector<float>(12, 1.0f),
                  std::vector<float>(5, 0.0f), std::vector<float>(5, 1.0f), 5);
  const torch::Tensor& w = fresh->main_weights()[0];  // [3, 6, 8]
  const double bound = std::sqrt(6.0 / (8.0 * 6.0));
  EXPECT_LE(w.abs().max().item<double>(), bound);
  EXPECT_GT(w.abs().max().item<double>(), 0.5 * bound);
  EXPECT_EQ(fresh->main_biases()[0].abs().max().item<double>(), 0.0);
  // The same seed draws the same weights.
  MoeModule again(module->shape(), std::vector<float>(12, 0.0f), std::vector<float>(12, 1.0f),
                  std::vector<float>(5, 0.0f), std::vector<float>(5, 1.0f), 5);
  EXPECT_TRUE(torch::equal(again->main_weights()[2], fresh->main_weights()[2]));
}

TEST(MoeModule, DropoutMasksFollowTheSeed) {
  MoeModule module = small_module(6);
  module->train();
  const torch::Tensor x = torch::ones({4, 12});
  module->set_dropout_seed(42);
  const torch::Tensor a = module->forward(x);
  module->set_dropout_seed(42);
  const torch::Tensor b = module->forward(x);
  module->set_dropout_seed(43);
  const torch::Tensor c = module->forward(x);
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_FALSE(torch::equal(a, c));
}

}  // namespace
}  // namespace mib::train
