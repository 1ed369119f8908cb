#include "mib/authoring/clip_roots.h"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <system_error>

#include "mib/offline/error.h"

namespace mib {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxNameLength = 1024;

bool ends_with_bvh(std::string_view name) {
  if (name.size() < 4) return false;
  std::string ext(name.substr(name.size() - 4));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".bvh";
}

// Whether `path` (a real path) is `root` (a real path) or lies below it, component by component
// (so "/data2" is not inside "/data").
bool is_inside(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

// The real path of `path` when it is a regular file inside `root`, else empty.
fs::path contained_file(const fs::path& path, const fs::path& root) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return {};
  const fs::path real = fs::canonical(path, ec);
  if (ec || !is_inside(real, root)) return {};
  return real;
}

std::string folder_list(const std::vector<std::string>& folders) {
  std::string list;
  for (const std::string& f : folders) list += (list.empty() ? "" : ", ") + f;
  return list;
}

}  // namespace

std::string clip_name_problem(std::string_view name) {
  if (name.empty()) return "is empty";
  if (name.size() > kMaxNameLength) {
    return fmt::format("is longer than {} characters", kMaxNameLength);
  }
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return "contains a control character";
    if (c == '\\') return "contains a backslash (separate folders with /)";
  }
  if (name.front() == '/') {
    return "is an absolute path (clip names are relative to a data folder)";
  }
  size_t begin = 0;
  while (begin <= name.size()) {
    const size_t end = std::min(name.find('/', begin), name.size());
    const std::string_view part = name.substr(begin, end - begin);
    if (part == "..") return "contains \"..\" (clip names stay inside the data folders)";
    if (part.empty() || part == ".") return "has an empty or \".\" folder part";
    begin = end + 1;
  }
  if (!ends_with_bvh(name)) return "is not a .bvh file";
  return {};
}

ClipRoots::ClipRoots(std::vector<std::string> folders) : folders_(std::move(folders)) {
  if (folders_.empty()) throw Error("no data folder given");
  for (const std::string& folder : folders_) {
    std::error_code ec;
    if (!fs::exists(folder, ec)) throw Error(fmt::format("{}: no such data folder", folder));
    if (!fs::is_directory(folder, ec)) throw Error(fmt::format("{}: not a folder", folder));
    const fs::path real = fs::canonical(folder, ec);
    if (ec) throw Error(fmt::format("{}: cannot open the data folder: {}", folder, ec.message()));
    canonical_.push_back(real);
  }
}

std::string ClipRoots::resolve(const std::string& name, const std::string& what) const {
  if (const std::string problem = clip_name_problem(name); !problem.empty()) {
    throw Error(fmt::format("{}: \"{}\" {}", what, name, problem));
  }
  for (size_t i = 0; i < folders_.size(); ++i) {
    const fs::path candidate = canonical_[i] / name;
    std::error_code ec;
    if (!fs::exists(candidate, ec)) continue;
    if (contained_file(candidate, canonical_[i]).empty()) {
      throw Error(fmt::format("{}: \"{}\" is not a file inside the data folder {}", what, name,
                              folders_[i]));
    }
    return (fs::path(folders_[i]) / name).string();
  }
  throw Error(fmt::format("{}: no clip \"{}\" in the data folder{} {}", what, name,
                          folders_.size() > 1 ? "s" : "", folder_list(folders_)));
}

std::vector<ClipRoots::Listed> ClipRoots::list(size_t max_entries) const {
  std::vector<Listed> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < canonical_.size() && out.size() < max_entries; ++i) {
    std::vector<Listed> found;
    std::set<std::string> here;  // every name in this folder, refused ones too (they hide later
                                 // folders' files from resolve())
    std::error_code ec;
    const auto options = fs::directory_options::skip_permission_denied;
    for (fs::recursive_directory_iterator it(canonical_[i], options, ec), end;
         !ec && it != end && found.size() < max_entries; it.increment(ec)) {
      const fs::path& path = it->path();
      if (path.filename().string().starts_with(".")) {
        it.disable_recursion_pending();
        continue;
      }
      const std::string name = path.lexically_relative(canonical_[i]).generic_string();
      if (!clip_name_problem(name).empty() || seen.count(name) > 0) continue;
      here.insert(name);
      const fs::path real = contained_file(path, canonical_[i]);
      if (real.empty()) continue;
      std::error_code size_ec;
      const std::uintmax_t bytes = fs::file_size(real, size_ec);
      found.push_back({name, static_cast<int>(i), size_ec ? 0 : bytes});
    }
    seen.insert(here.begin(), here.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  std::sort(out.begin(), out.end(), [](const Listed& a, const Listed& b) {
    return a.name != b.name ? a.name < b.name : a.folder < b.folder;
  });
  if (out.size() > max_entries) out.resize(max_entries);
  return out;
}

void resolve_plan_clips(const ClipRoots& roots, bool allow_absolute, KeysFile* plan) {
  const std::string prefix = plan->path.empty() ? std::string() : plan->path + ": ";
  const auto resolve = [&](ClipFrameRef* ref, const std::string& field) {
    // A key without a clip (a partial key) has no pose to find.
    if (ref->clip.empty() || (allow_absolute && fs::path(ref->clip).is_absolute())) return;
    ref->clip = roots.resolve(ref->clip, prefix + field);
  };
  resolve(&plan->start, "start.clip");
  for (size_t k = 0; k < plan->keys.size(); ++k) {
    resolve(&plan->keys[k].pose, fmt::format("keys[{}].clip", k));
  }
}

}  // namespace mib
