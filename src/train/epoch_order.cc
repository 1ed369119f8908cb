#include "epoch_order.h"

#include <numeric>
#include <random>
#include <utility>

namespace mib::train {

std::vector<long long> epoch_order(long long total, long long count, std::uint64_t seed,
                                   int epoch) {
  std::mt19937_64 rng(seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(epoch + 1)));
  std::vector<long long> order(static_cast<size_t>(total));
  std::iota(order.begin(), order.end(), 0LL);
  for (long long i = 0; i < count; ++i) {
    const long long j = i + static_cast<long long>(rng() % static_cast<std::uint64_t>(total - i));
    std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(j)]);
  }
  order.resize(static_cast<size_t>(count));
  return order;
}

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (a + 1) + 0xBF58476D1CE4E5B9ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace mib::train
