// MoeNetwork against a direct double-precision implementation of model.h's equations (blending
// weight matrices, as the reference system describes it), its options, and its allocation-free
// predict(); MoeBatchNetwork against MoeNetwork, column by column.
#include "mib/runtime/moe_network.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "mib/runtime/moe_batch_network.h"
#include "runtime/model_test_support.h"

// Counting replacements of the global allocation functions (and, where the C library allows it
// and no sanitizer owns malloc, of malloc itself, which Eigen uses): predict() must not allocate.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Out of line, so that the compiler does not pair an inlined new with free() and warn.
__attribute__((noinline)) void* counted_allocate(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
__attribute__((noinline)) void counted_free(void* p) { std::free(p); }

void* operator new(std::size_t size) {
  if (void* p = counted_allocate(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_allocate(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_allocate(size);
}
void operator delete(void* p) noexcept { counted_free(p); }
void operator delete[](void* p) noexcept { counted_free(p); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p); }

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MIB_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define MIB_TEST_SANITIZED 1
#endif
#if defined(__GLIBC__) && !defined(MIB_TEST_SANITIZED)
#define MIB_TEST_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void* malloc(size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? ENOMEM : 0;
}
void* aligned_alloc(size_t alignment, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
}
#endif

namespace mib {
namespace {

using VectorD = Eigen::VectorXd;
using MatrixD = Eigen::MatrixXd;

void elu(VectorD& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = v[i] > 0.0 ? v[i] : std::expm1(v[i]);
}

VectorD gather(const VectorD& v, const std::vector<int>& indices) {
  VectorD out(static_cast<Eigen::Index>(indices.size()));
  for (size_t i = 0; i < indices.size(); ++i) out[static_cast<Eigen::Index>(i)] = v[indices[i]];
  return out;
}

VectorD reference_gate(const RuntimeModel& model, const VectorD& xn) {
  const MoeWeights& w = model.weights;
  if (w.gating.empty()) return VectorD::Ones(1);
  VectorD h = gather(xn, w.gating_inputs);
  for (size_t l = 0; l < 3; ++l) {
    h = w.gating[l].weight.cast<double>() * h + w.gating[l].bias.cast<double>();
    if (l < 2) elu(h);
  }
  const VectorD e = (h.array() - h.maxCoeff()).exp();
  return e / e.sum();
}

// The network with per-sample blended weights W_l = sum_e g_e W_l^e, in double. With `skip`,
// experts below it (except the largest) get weight 0 and the rest are renormalised.
VectorD reference_predict(const RuntimeModel& model, const Eigen::VectorXf& x, float skip = 0.0f) {
  const MoeWeights& w = model.weights;
  const VectorD xn =
      (x.cast<double>() - w.input_mean.cast<double>()).array() / w.input_std.cast<double>().array();
  VectorD g = reference_gate(model, xn);
  Eigen::Index best = 0;
  g.maxCoeff(&best);
  for (Eigen::Index e = 0; e < g.size(); ++e) {
    if (e != best && g[e] < skip) g[e] = 0.0;
  }
  g /= g.sum();
  VectorD h = gather(xn, w.main_inputs);
  for (int l = 0; l < 3; ++l) {
    const DenseLayer& first = w.main[l].experts[0];
    MatrixD weight = MatrixD::Zero(first.weight.rows(), first.weight.cols());
    VectorD bias = VectorD::Zero(first.bias.size());
    for (int e = 0; e < w.experts(); ++e) {
      weight += g[e] * w.main[l].experts[e].weight.cast<double>();
      bias += g[e] * w.main[l].experts[e].bias.cast<double>();
    }
    h = weight * h + bias;
    if (l < 2) elu(h);
  }
  return h.array() * w.output_std.cast<double>().array() + w.output_mean.cast<double>().array();
}

// Largest difference relative to the largest magnitude of `expected`.
double relative_error(const Eigen::VectorXf& actual, const VectorD& expected) {
  return (actual.cast<double>() - expected).cwiseAbs().maxCoeff() /
         std::max(1e-30, expected.cwiseAbs().maxCoeff());
}

double relative_error(const Eigen::VectorXf& actual, const Eigen::VectorXf& expected) {
  return relative_error(actual, VectorD(expected.cast<double>()));
}

Eigen::VectorXf run(MoeNetwork& network, const Eigen::VectorXf& x) {
  Eigen::VectorXf y(network.output_size());
  network.predict(x, y);
  return y;
}

bool bits_equal(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), static_cast<size_t>(a.size()) * sizeof(float)) == 0;
}

test::TestModelShape skewed_shape() {
  test::TestModelShape shape;
  shape.gate_bias_spread = 2.0f;
  return shape;
}

std::vector<MoeOptions> every_option() {
  std::vector<MoeOptions> options;
  for (WeightPrecision p : {WeightPrecision::kFloat32, WeightPrecision::kFloat16,
                            WeightPrecision::kBFloat16, WeightPrecision::kInt8}) {
    for (int isa : {0, 1, 2}) {  // portable, AVX2, AVX-512 where the processor has them
      for (float skip : {0.0f, 0.1f}) {
        options.push_back(
            MoeOptions{.skip_gate_below = skip, .weights = p, .simd = isa > 0, .avx512 = isa > 1});
      }
    }
  }
  return options;
}

TEST(MoeNetworkTest, MatchesTheBlendedWeightReference) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 21);
  ASSERT_EQ(validate_model(model), "");
  MoeNetwork network(model);
  EXPECT_EQ(network.input_size(), 229);
  EXPECT_EQ(network.kernel(), MoeKernel::kEigenFloat32);
  EXPECT_STREQ(network.kernel_name(), "eigen-float32");
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    const Eigen::VectorXf x = test::make_test_input(model, seed);
    const Eigen::VectorXf y = run(network, x);
    EXPECT_LT(relative_error(y, reference_predict(model, x)), 1e-5) << seed;
    const VectorD xn = (x.cast<double>() - model.weights.input_mean.cast<double>()).array() /
                       model.weights.input_std.cast<double>().array();
    EXPECT_LT(relative_error(network.gate(), reference_gate(model, xn)), 1e-5);
    EXPECT_NEAR(network.gate().sum(), 1.0f, 1e-6f);
    EXPECT_TRUE(bits_equal(network.blend(), network.gate()));
    EXPECT_EQ(network.active_experts(), 4);
  }
}

TEST(MoeNetworkTest, SingleExpertNeedsNoGating) {
  test::TestModelShape shape;
  shape.experts = 1;
  shape.dims.phase_channels = 0;
  const RuntimeModel model = test::make_test_model(shape, 8);
  ASSERT_EQ(validate_model(model), "");
  for (const MoeOptions& options : every_option()) {
    MoeNetwork network(model, options);
    RuntimeModel rounded = model;
    round_weights(options.weights, &rounded);
    const Eigen::VectorXf x = test::make_test_input(model, 3);
    // int8 also rounds each layer's input to 16 bits.
    EXPECT_LT(relative_error(run(network, x), reference_predict(rounded, x)),
              options.weights == WeightPrecision::kInt8 ? 2e-4 : 1e-5);
    ASSERT_EQ(network.gate().size(), 1);
    EXPECT_EQ(network.gate()[0], 1.0f);
  }
}

TEST(MoeNetworkTest, SkippingNothingIsTheFullNetwork) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 22);
  MoeNetwork full(model);
  MoeNetwork zero(model, MoeOptions{.skip_gate_below = 0.0f});
  const Eigen::VectorXf x = test::make_test_input(model, 5);
  EXPECT_TRUE(bits_equal(run(full, x), run(zero, x)));
}

TEST(MoeNetworkTest, SkippingRenormalisesTheKeptExperts) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 23);
  const float skip = 0.15f;
  MoeNetwork network(model, MoeOptions{.skip_gate_below = skip});
  int skipped = 0;
  for (uint32_t seed = 1; seed <= 16; ++seed) {
    const Eigen::VectorXf x = test::make_test_input(model, seed);
    const Eigen::VectorXf y = run(network, x);
    EXPECT_LT(relative_error(y, reference_predict(model, x, skip)), 1e-5) << seed;
    EXPECT_NEAR(network.blend().sum(), 1.0f, 1e-6f);
    int active = 0;
    for (int e = 0; e < 4; ++e) {
      if (network.blend()[e] > 0.0f) {
        ++active;
      } else {
        EXPECT_LT(network.gate()[e], skip);
      }
    }
    EXPECT_EQ(active, network.active_experts());
    skipped += 4 - active;
  }
  EXPECT_GT(skipped, 0) << "the test model's gates should let some experts be skipped";
  // A threshold above every gate keeps only the largest expert.
  MoeNetwork one(model, MoeOptions{.skip_gate_below = 2.0f});
  const Eigen::VectorXf x = test::make_test_input(model, 1);
  EXPECT_LT(relative_error(run(one, x), reference_predict(model, x, 2.0f)), 1e-5);
  EXPECT_EQ(one.active_experts(), 1);
  EXPECT_LT(one.streamed_weight_bytes(), network.streamed_weight_bytes() + 1);
}

TEST(MoeNetworkTest, SixteenBitWeightsComputeTheRoundedModel) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 24);
  for (WeightPrecision p : {WeightPrecision::kFloat16, WeightPrecision::kBFloat16}) {
    RuntimeModel rounded = model;
    round_weights(p, &rounded);
    MoeNetwork float32(rounded);
    MoeNetwork simd(model, MoeOptions{.weights = p, .simd = true});
    MoeNetwork portable(model, MoeOptions{.weights = p, .simd = false});
    EXPECT_EQ(portable.kernel(), MoeKernel::kPortable);
    EXPECT_NE(simd.kernel(), MoeKernel::kEigenFloat32);
    std::printf("[ info ] %s: kernels %s and %s\n", precision_name(p), simd.kernel_name(),
                portable.kernel_name());
    for (uint32_t seed = 1; seed <= 8; ++seed) {
      const Eigen::VectorXf x = test::make_test_input(model, seed);
      const Eigen::VectorXf expected = run(float32, x);
      EXPECT_LT(relative_error(run(simd, x), expected), 1e-5) << seed;
      EXPECT_LT(relative_error(run(portable, x), expected), 1e-5) << seed;
      // ... and differ from the unrounded float32 network by about the rounding.
      const double rounding = relative_error(expected, reference_predict(model, x));
      EXPECT_LT(rounding, p == WeightPrecision::kFloat16 ? 1e-2 : 5e-2);
      EXPECT_GT(rounding, 1e-6);
    }
    EXPECT_LT(simd.streamed_weight_bytes(), float32.streamed_weight_bytes() * 6 / 10);
  }
}

// int8 weights: the int8-rounded model up to the 16-bit rounding of each layer's input, and the
// same bits from every kernel (the sums are exact integers). A wide hidden layer (600 > 516
// inputs) takes the activations' narrower range.
TEST(MoeNetworkTest, Int8WeightsComputeTheRoundedModel) {
  for (int hidden : {19, 600}) {
    test::TestModelShape shape = skewed_shape();
    shape.hidden = hidden;
    const RuntimeModel model = test::make_test_model(shape, 29);
    RuntimeModel rounded = model;
    round_weights(WeightPrecision::kInt8, &rounded);
    MoeNetwork float32(rounded);
    MoeNetwork unrounded(model);
    MoeNetwork avx512(model, kFastMoeOptions);
    MoeNetwork avx2(model, MoeOptions{.weights = WeightPrecision::kInt8, .avx512 = false});
    MoeNetwork portable(model, MoeOptions{.weights = WeightPrecision::kInt8, .simd = false});
    EXPECT_EQ(portable.kernel(), MoeKernel::kPortable);
    EXPECT_STREQ(portable.kernel_name(), "portable-int8");
    EXPECT_NE(avx2.kernel(), MoeKernel::kAvx512);
    std::printf("[ info ] int8, hidden %d: kernels %s, %s and %s\n", hidden, avx512.kernel_name(),
                avx2.kernel_name(), portable.kernel_name());
    double worst_activation = 0.0, worst_rounding = 0.0;
    for (uint32_t seed = 1; seed <= 8; ++seed) {
      const Eigen::VectorXf x = test::make_test_input(model, seed);
      const Eigen::VectorXf y = run(portable, x);
      EXPECT_TRUE(bits_equal(run(avx2, x), y)) << seed;
      EXPECT_TRUE(bits_equal(run(avx512, x), y)) << seed;
      const Eigen::VectorXf expected = run(float32, x);
      EXPECT_TRUE(bits_equal(avx512.blend(), float32.blend()));
      worst_activation = std::max(worst_activation, relative_error(y, expected));
      worst_rounding = std::max(worst_rounding, relative_error(y, run(unrounded, x)));
    }
    std::printf("[ info ] int8, hidden %d: against the rounded model %.2g, the float32 one %.2g\n",
                hidden, worst_activation, worst_rounding);
    EXPECT_LT(worst_activation, 2e-4);
    EXPECT_LT(worst_rounding, 5e-2);
    EXPECT_GT(worst_rounding, 1e-5);
    // A quarter of the weight bytes, plus the float32 biases and row scales.
    EXPECT_LT(avx512.streamed_weight_bytes(),
              unrounded.streamed_weight_bytes() * (hidden > 100 ? 27 : 40) / 100);
  }
}

TEST(MoeNetworkTest, Int8KeepsZeroAndNonFiniteInputsDefined) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 30);
  for (bool simd : {false, true}) {
    MoeNetwork network(model, MoeOptions{.weights = WeightPrecision::kInt8, .simd = simd});
    MoeNetwork float32(model);
    // The mean input normalises to zeros: the main network's first layer sees only zeros.
    const Eigen::VectorXf mean = model.weights.input_mean;
    EXPECT_LT(relative_error(run(network, mean), run(float32, mean)), 5e-2);
    Eigen::VectorXf bad = test::make_test_input(model, 1);
    bad[model.weights.main_inputs[0]] = std::numeric_limits<float>::infinity();
    bad[model.weights.main_inputs[1]] = std::numeric_limits<float>::quiet_NaN();
    const Eigen::VectorXf y = run(network, bad);  // no undefined behaviour (the sanitizers run it)
    EXPECT_EQ(y.size(), network.output_size());
  }
}

TEST(MoeNetworkTest, LargeLogitsGiveFiniteGates) {
  RuntimeModel model = test::make_test_model({}, 25);
  model.weights.gating[2].bias.setConstant(1e4f);
  model.weights.gating[2].bias[1] = 2e4f;
  MoeNetwork network(model);
  const Eigen::VectorXf y = run(network, test::make_test_input(model, 1));
  EXPECT_TRUE(y.allFinite());
  EXPECT_TRUE(network.gate().allFinite());
  EXPECT_NEAR(network.gate()[1], 1.0f, 1e-6f);
}

TEST(MoeNetworkTest, SameInputGivesTheSameBits) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 26);
  for (const MoeOptions& options : every_option()) {
    MoeNetwork network(model, options);
    const Eigen::VectorXf x = test::make_test_input(model, 1);
    const Eigen::VectorXf first = run(network, x);
    run(network, test::make_test_input(model, 2));
    EXPECT_TRUE(bits_equal(first, run(network, x))) << network.kernel_name();
    MoeNetwork other(model, options);
    EXPECT_TRUE(bits_equal(first, run(other, x))) << network.kernel_name();
  }
}

TEST(MoeNetworkTest, CopiesOutliveTheOriginal) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 28);
  const Eigen::VectorXf x = test::make_test_input(model, 1);
  auto original =
      std::make_unique<MoeNetwork>(model, MoeOptions{.weights = WeightPrecision::kFloat16});
  const Eigen::VectorXf expected = run(*original, x);
  MoeNetwork copy = *original;
  original.reset();
  EXPECT_TRUE(bits_equal(run(copy, x), expected));
}

TEST(MoeNetworkTest, PredictAllocatesNothing) {
#if !defined(MIB_TEST_COUNTS_MALLOC)
  std::printf("[ info ] counting operator new only (malloc belongs to the sanitizer)\n");
#endif
  for (bool single : {false, true}) {
    test::TestModelShape shape = skewed_shape();
    if (single) {
      shape.experts = 1;
      shape.dims.phase_channels = 0;
    }
    const RuntimeModel model = test::make_test_model(shape, 27);
    for (const MoeOptions& options : every_option()) {
      MoeNetwork network(model, options);
      const Eigen::VectorXf x = test::make_test_input(model, 1);
      Eigen::VectorXf y(network.output_size());
      // A column of a matrix: predict() takes any contiguous vector without copying.
      Eigen::MatrixXf batch(network.output_size(), 2);
      const long before = g_allocations.load();
      network.predict(x, y);
      network.predict(x, batch.col(1));
      const long after = g_allocations.load();
      EXPECT_EQ(after - before, 0) << network.kernel_name() << " skip " << options.skip_gate_below;
      EXPECT_TRUE(bits_equal(y, batch.col(1)));
    }
  }
  // The counter does see allocations: operator new, and Eigen's (malloc) where it is counted.
  long before = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
#if defined(MIB_TEST_COUNTS_MALLOC)
  before = g_allocations.load();
  {
    Eigen::VectorXf heap = Eigen::VectorXf::Zero(1000);
    EXPECT_EQ(heap.sum(), 0.0f);
  }
  EXPECT_EQ(g_allocations.load() - before, 1);
#endif
}

Eigen::MatrixXf make_inputs(const RuntimeModel& model, int count, uint32_t first_seed) {
  Eigen::MatrixXf x(model.weights.input_mean.size(), count);
  for (int j = 0; j < count; ++j) {
    x.col(j) = test::make_test_input(model, first_seed + static_cast<uint32_t>(j));
  }
  return x;
}

TEST(MoeBatchNetworkTest, EqualsPredictColumnByColumn) {
  for (bool single : {false, true}) {
    test::TestModelShape shape = skewed_shape();
    if (single) {
      shape.experts = 1;
      shape.dims.phase_channels = 0;
    }
    const RuntimeModel model = test::make_test_model(shape, 31);
    for (const MoeOptions& options : every_option()) {
      MoeNetwork network(model, options);
      MoeBatchNetwork batch(model, options, 13);
      MoeBatchNetwork shared(network, 13);
      if (!options.simd) {
        EXPECT_EQ(batch.kernel(), MoeKernel::kPortable);
      } else if (!options.avx512) {
        EXPECT_NE(batch.kernel(), MoeKernel::kAvx512);
      }
      if (options.skip_gate_below == 0.0f) {
        std::printf("[ info ] %s batch kernel %s\n", precision_name(options.weights),
                    batch.kernel_name());
      }
      EXPECT_EQ(batch.input_size(), network.input_size());
      EXPECT_EQ(batch.max_batch(), 13);
      for (int size : {1, 2, 3, 4, 7, 13}) {
        const Eigen::MatrixXf x = make_inputs(model, size, 100 + static_cast<uint32_t>(size));
        Eigen::MatrixXf y(batch.output_size(), size), z(batch.output_size(), size);
        batch.predict_batch(x, y);
        shared.predict_batch(x, z);
        int expert_columns = 0;
        for (int j = 0; j < size; ++j) {
          const Eigen::VectorXf expected = run(network, x.col(j));
          EXPECT_LT(relative_error(y.col(j), expected), 1e-5)
              << batch.kernel_name() << " skip " << options.skip_gate_below << " batch " << size
              << " column " << j;
          EXPECT_TRUE(bits_equal(z.col(j), y.col(j)));
          EXPECT_TRUE(bits_equal(batch.blend().col(j), network.blend()));
          expert_columns += network.active_experts();
        }
        EXPECT_EQ(batch.active_expert_columns(), expert_columns);
        EXPECT_LE(batch.streamed_weight_bytes(),
                  network.streamed_weight_bytes() * static_cast<size_t>(model.weights.experts()));
      }
    }
  }
}

TEST(MoeBatchNetworkTest, SkippingStreamsOnlyTheUsedExperts) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 32);
  MoeBatchNetwork all(model, MoeOptions{}, 4);
  MoeBatchNetwork one(model, MoeOptions{.skip_gate_below = 2.0f}, 4);
  const Eigen::MatrixXf x = make_inputs(model, 1, 7);
  Eigen::MatrixXf y(all.output_size(), 1);
  all.predict_batch(x, y);
  one.predict_batch(x, y);
  EXPECT_EQ(all.active_expert_columns(), 4);
  EXPECT_EQ(one.active_expert_columns(), 1);
  EXPECT_LT(one.streamed_weight_bytes(), all.streamed_weight_bytes());
}

TEST(MoeBatchNetworkTest, PredictBatchAllocatesNothing) {
  const RuntimeModel model = test::make_test_model(skewed_shape(), 33);
  for (const MoeOptions& options : every_option()) {
    MoeBatchNetwork network(model, options, 8);
    const Eigen::MatrixXf x = make_inputs(model, 8, 1);
    Eigen::MatrixXf y(network.output_size(), 8);
    const long before = g_allocations.load();
    network.predict_batch(x, y);
    network.predict_batch(x.leftCols(3), y.leftCols(3));
    network.predict_batch(x.col(5), y.col(5));
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0) << network.kernel_name() << " skip " << options.skip_gate_below;
  }
}

}  // namespace
}  // namespace mib
