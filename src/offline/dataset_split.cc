#include "mib/offline/dataset_split.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <system_error>

#include "mib/offline/error.h"

namespace mib {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_letter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

// Advances `i` over characters satisfying `pred`; true if it moved.
template <typename Pred>
bool skip(const std::string& s, size_t* i, Pred pred) {
  const size_t start = *i;
  while (*i < s.size() && pred(s[*i])) ++*i;
  return *i > start;
}

// "dataset-N_<content>_<style>_<take>": the 3-digit take, or "".
std::string bandai_take(const std::string& stem) {
  const std::string prefix = "dataset-";
  size_t i = prefix.size();
  if (stem.compare(0, prefix.size(), prefix) != 0 || !skip(stem, &i, is_digit) ||
      i >= stem.size() || stem[i] != '_' || stem.size() < i + 6) {
    return "";
  }
  const size_t take = stem.size() - 3;
  if (stem[take - 1] != '_' || take - 1 <= i + 1) return "";
  for (size_t k = take; k < stem.size(); ++k) {
    if (!is_digit(stem[k])) return "";
  }
  return stem.substr(take);
}

// "<theme><take>_subject<N>[_...]": N, or "".
std::string lafan_subject(const std::string& stem) {
  size_t i = 0;
  const std::string marker = "_subject";
  if (!skip(stem, &i, is_letter) || !skip(stem, &i, is_digit) ||
      stem.compare(i, marker.size(), marker) != 0) {
    return "";
  }
  i += marker.size();
  const size_t start = i;
  if (!skip(stem, &i, is_digit) || (i < stem.size() && stem[i] != '_')) return "";
  return stem.substr(start, i - start);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

}  // namespace

bool parse_dataset_split(std::string_view text, DatasetSplit* out) {
  if (text == "train") {
    *out = DatasetSplit::kTrain;
  } else if (text == "test") {
    *out = DatasetSplit::kTest;
  } else if (text == "all") {
    *out = DatasetSplit::kAll;
  } else {
    return false;
  }
  return true;
}

const char* dataset_split_name(DatasetSplit split) {
  switch (split) {
    case DatasetSplit::kTrain:
      return "train";
    case DatasetSplit::kTest:
      return "test";
    case DatasetSplit::kAll:
      break;
  }
  return "all";
}

bool is_test_clip(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  static const std::set<std::string> dog_test = {"D1_006_KAN01_002", "D1_010_KAN01_004",
                                                 "D1_047z_KAN01_005", "D1_053_KAN01_002",
                                                 "D1_ex04_KAN02_004"};
  if (const std::string take = bandai_take(stem); !take.empty()) return take.back() == '0';
  if (const std::string subject = lafan_subject(stem); !subject.empty()) return subject == "4";
  return dog_test.count(stem) > 0;
}

std::vector<std::string> find_motion_files(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  std::set<std::string> seen;
  for (const std::string& path : paths) {
    std::error_code ec;
    const std::filesystem::file_status status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) {
      throw Error(path + ": no such file or folder");
    }
    std::vector<std::string> found;
    if (std::filesystem::is_directory(status)) {
      for (auto it = std::filesystem::recursive_directory_iterator(path, ec);
           !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec) && lower(it->path().extension().string()) == ".bvh") {
          found.push_back(it->path().string());
        }
      }
      if (ec) throw Error("cannot list " + path + ": " + ec.message());
      std::sort(found.begin(), found.end());
    } else {
      found.push_back(path);
    }
    for (std::string& file : found) {
      if (seen.insert(file).second) files.push_back(std::move(file));
    }
  }
  return files;
}

std::vector<std::string> select_split(const std::vector<std::string>& files, DatasetSplit split) {
  std::vector<std::string> selected;
  for (const std::string& file : files) {
    if (split == DatasetSplit::kAll || is_test_clip(file) == (split == DatasetSplit::kTest)) {
      selected.push_back(file);
    }
  }
  return selected;
}

}  // namespace mib
