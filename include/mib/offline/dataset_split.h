// Which clips a dataset build reads: motion files found under folders, and the project's fixed
// train/test splits (shared/data/README.md), decided from file names alone so that every tool
// agrees on them.
#ifndef MIB_OFFLINE_DATASET_SPLIT_H_
#define MIB_OFFLINE_DATASET_SPLIT_H_

#include <string>
#include <string_view>
#include <vector>

namespace mib {

enum class DatasetSplit { kTrain, kTest, kAll };

// "train", "test" or "all"; false otherwise.
bool parse_dataset_split(std::string_view text, DatasetSplit* out);
const char* dataset_split_name(DatasetSplit split);

// Whether a clip is in the test split of its dataset, by file name:
//   - Bandai Namco "dataset-N_<content>_<style>_<take>.bvh": the 3-digit take ends in 0;
//   - LaFAN1 "<theme><take>_subject<N>[...].bvh": subject 4, held out for validation (subject 5,
//     the benchmark test set, is not in the data);
//   - MANN dog: D1_006_KAN01_002, D1_010_KAN01_004, D1_047z_KAN01_005, D1_053_KAN01_002,
//     D1_ex04_KAN02_004;
//   - any other name: training.
bool is_test_clip(const std::string& path);

// BVH files (extension in any case) given directly or found recursively under folders, each
// argument's files sorted by path, duplicates dropped. Throws Error for a path that does not
// exist.
std::vector<std::string> find_motion_files(const std::vector<std::string>& paths);

// The files of `split`, in their order.
std::vector<std::string> select_split(const std::vector<std::string>& files, DatasetSplit split);

}  // namespace mib

#endif  // MIB_OFFLINE_DATASET_SPLIT_H_
