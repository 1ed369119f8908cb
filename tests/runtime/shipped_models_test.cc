// Every model shipped in models/ loads and stays within the size a shipped model may take (issue
// 7: at most 20 MB, 20,000,000 bytes), so that a model replaced by a larger ensemble or a wider
// precision fails here rather than in a user's clone.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mib/runtime/delta_model.h"
#include "mib/runtime/model.h"

namespace mib {
namespace {

constexpr std::uintmax_t kMaxModelBytes = 20'000'000;

std::vector<std::filesystem::path> shipped(const std::string& extension) {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(MIB_SOURCE_DIR) + "/models")) {
    if (entry.is_regular_file() && entry.path().extension() == extension)
      paths.push_back(entry.path());
  }
  return paths;
}

TEST(ShippedModels, PhaseGatedModelsLoadWithinTheSizeBudget) {
  const std::vector<std::filesystem::path> paths = shipped(".mib");
  EXPECT_GE(paths.size(), 3u);  // Bandai Namco, LaFAN1, the dog
  for (const std::filesystem::path& path : paths) {
    EXPECT_LE(std::filesystem::file_size(path), kMaxModelBytes) << path;
    RuntimeModel model;
    std::string error;
    EXPECT_TRUE(read_model(path.string(), &model, &error)) << error;
  }
}

TEST(ShippedModels, ResidualInterpolationModelsLoadWithinTheSizeBudget) {
  const std::vector<std::filesystem::path> paths = shipped(".mibdelta");
  EXPECT_GE(paths.size(), 1u);
  for (const std::filesystem::path& path : paths) {
    EXPECT_LE(std::filesystem::file_size(path), kMaxModelBytes) << path;
    DeltaModel model;
    std::string error;
    ASSERT_TRUE(read_delta_model(path.string(), &model, &error)) << error;
    EXPECT_GE(model.networks.size(), 1u) << path;
  }
}

}  // namespace
}  // namespace mib
