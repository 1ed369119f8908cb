#include "mib/offline/clip_labels.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib {
namespace {

std::vector<std::string> read_label_names(const std::string& path) {
  std::vector<std::string> names;
  std::istringstream lines(read_file(path));
  std::string line;
  while (std::getline(lines, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) {
      line.pop_back();
    }
    if (!line.empty()) names.push_back(line);
  }
  return names;
}

void add_new(const std::vector<std::string>& names, std::vector<std::string>* all) {
  for (const std::string& name : names) {
    if (label_index(*all, name) < 0) all->push_back(name);
  }
}

}  // namespace

int label_index(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

const ClipLabelCatalog::Names& ClipLabelCatalog::names_for(const std::string& dataset_dir) {
  auto it = datasets_.find(dataset_dir);
  if (it != datasets_.end()) return it->second;
  Names names;
  names.contents = read_label_names(dataset_dir + "/cfg/content_label.txt");
  names.styles = read_label_names(dataset_dir + "/cfg/style_label.txt");
  add_new(names.contents, &contents_);
  add_new(names.styles, &styles_);
  return datasets_.emplace(dataset_dir, std::move(names)).first->second;
}

void ClipLabelCatalog::add_dataset_of(const std::string& clip_path) {
  const std::string dataset_dir = std::filesystem::path(clip_path).parent_path().parent_path().string();
  const std::string dir = dataset_dir.empty() ? "." : dataset_dir;
  if (datasets_.count(dir) != 0) return;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(dir + "/cfg/style_label.txt", ec) &&
      !std::filesystem::is_regular_file(dir + "/cfg/content_label.txt", ec)) {
    return;
  }
  names_for(dir);
}

std::optional<ClipLabels> ClipLabelCatalog::read(const std::string& clip_path) {
  const std::filesystem::path clip(clip_path);
  std::filesystem::path label_path = clip;
  label_path.replace_extension(".json");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(label_path, ec)) return std::nullopt;
  const std::string label_file = label_path.string();
  const std::string dataset_dir = clip.parent_path().parent_path().string();
  const Names& names = names_for(dataset_dir.empty() ? "." : dataset_dir);
  int content = -1;
  int style = -1;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_file(label_file));
    content = j.at("content").get<int>();
    style = j.at("style").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(label_file + ": expected {\"content\": id, \"style\": id} (" + e.what() + ")");
  }
  if (content < 0 || content >= static_cast<int>(names.contents.size()) || style < 0 ||
      style >= static_cast<int>(names.styles.size())) {
    throw Error(label_file + ": label id out of range (content " + std::to_string(content) +
                " of " + std::to_string(names.contents.size()) + ", style " +
                std::to_string(style) + " of " + std::to_string(names.styles.size()) + " in " +
                dataset_dir + "/cfg)");
  }
  return ClipLabels{names.contents[content], names.styles[style]};
}

}  // namespace mib
