#include "mib/eval/eval_clips.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <exception>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "mib/core/clip_ops.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"

namespace mib::eval {
namespace {

namespace fs = std::filesystem;

bool has_bvh_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".bvh";
}

bool all_digits(const std::string& text) {
  return !text.empty() && std::all_of(text.begin(), text.end(),
                                      [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

std::vector<std::string> expand_motion_inputs(const std::vector<std::string>& arguments) {
  std::vector<std::string> result;
  std::set<std::string> seen;
  auto add = [&](const fs::path& path) {
    const std::string key = fs::weakly_canonical(path).string();
    if (seen.insert(key).second) result.push_back(path.string());
  };
  for (const std::string& argument : arguments) {
    const fs::path path(argument);
    std::error_code error;
    if (fs::is_directory(path, error)) {
      std::vector<fs::path> found;
      for (const auto& entry : fs::recursive_directory_iterator(path, error)) {
        if (entry.is_regular_file() && has_bvh_extension(entry.path()))
          found.push_back(entry.path());
      }
      if (error) throw Error(argument + ": cannot list folder: " + error.message());
      if (found.empty()) throw Error(argument + ": folder holds no .bvh files");
      std::sort(found.begin(), found.end());
      for (const fs::path& file : found) add(file);
    } else if (fs::is_regular_file(path, error)) {
      add(path);
    } else {
      throw Error(argument + ": no such file or folder");
    }
  }
  return result;
}

std::string motion_class_from_path(const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  std::vector<std::string> parts;
  for (size_t begin = 0;;) {
    const size_t end = stem.find('_', begin);
    parts.push_back(stem.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  // Bandai Namco: dataset-N_{content}_{style}_{take}; content and style use '-', never '_'.
  if (parts.size() == 4 && parts[0].starts_with("dataset-") && all_digits(parts[0].substr(8)) &&
      !parts[1].empty() && !parts[2].empty() && all_digits(parts[3])) {
    return parts[1];
  }
  // LaFAN1: {theme}{take}_subject{N}.
  if (parts.size() == 2 && parts[1].starts_with("subject") && all_digits(parts[1].substr(7))) {
    const std::string& head = parts[0];
    size_t digits = head.size();
    while (digits > 0 && std::isdigit(static_cast<unsigned char>(head[digits - 1]))) --digits;
    if (digits > 0 && digits < head.size()) return head.substr(0, digits);
  }
  return "";
}

std::vector<EvalClip> read_eval_clips(const std::vector<std::string>& paths, int threads,
                                      const ReadProgress& progress) {
  const int total = static_cast<int>(paths.size());
  std::vector<EvalClip> clips(paths.size());
  std::vector<std::exception_ptr> errors(paths.size());
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto work = [&] {
    for (int i = next++; i < total; i = next++) {
      try {
        EvalClip& clip = clips[static_cast<size_t>(i)];
        clip.path = paths[static_cast<size_t>(i)];
        clip.label = motion_class_from_path(clip.path);
        clip.clip = read_bvh(clip.path);
        make_quaternions_continuous(&clip.clip);
      } catch (...) {
        errors[static_cast<size_t>(i)] = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (progress) progress(done, total);
    }
  };
  const int workers = std::clamp(threads, 1, std::max(1, total));
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& thread : pool) thread.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return clips;
}

}  // namespace mib::eval
