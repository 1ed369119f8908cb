// Data folders that clips are named relative to: what `mib serve --data` browses and serves, and
// what `mib generate --data` looks a keys file's clips up in.
//
// A clip name is a relative path with '/' separators ("walk.bvh", "subject1/run.bvh"). It resolves
// to the first folder (in the order given) that holds a regular file of that name. Names that could
// reach outside the folders are refused before the file system is asked: absolute paths, "..",
// backslashes, control characters, names not ending in ".bvh"; and a file whose real path (symlinks
// followed) lies outside its folder is refused too. Nothing here writes into the folders.
#ifndef MIB_AUTHORING_CLIP_ROOTS_H_
#define MIB_AUTHORING_CLIP_ROOTS_H_

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mib/offline/keys_file.h"

namespace mib {

// Empty when `name` is a well-formed clip name (above), else what is wrong with it ("is an
// absolute path", "contains \"..\"", ...). Only looks at the text.
std::string clip_name_problem(std::string_view name);

class ClipRoots {
 public:
  // Throws Error naming the folder when one does not exist or is not a folder, or when none is
  // given.
  explicit ClipRoots(std::vector<std::string> folders);

  const std::vector<std::string>& folders() const { return folders_; }

  // The file of clip `name`: its folder as given joined with the name. Throws Error starting with
  // `what` (e.g. "keys[1].clip") for a malformed name, a clip in none of the folders, or a file
  // that leaves its folder through a symlink.
  std::string resolve(const std::string& name, const std::string& what) const;

  struct Listed {
    std::string name;  // relative to its folder, '/' separators
    int folder = 0;    // index into folders()
    std::uintmax_t bytes = 0;
  };
  // Every .bvh file under the folders, recursively, sorted by name; hidden files and folders
  // (a leading '.') are skipped, and so are files resolve() would refuse. A name found in several
  // folders is listed once, for the first (the one resolve() finds). At most `max_entries`.
  std::vector<Listed> list(size_t max_entries = 100000) const;

 private:
  std::vector<std::string> folders_;              // as given, for messages and paths
  std::vector<std::filesystem::path> canonical_;  // real paths, for the containment check
};

// Replaces the clip name of `plan`'s start and keys (those that have one) with its file in
// `roots`. Absolute names are kept as they are when `allow_absolute` (the command line, whose user
// names their own files), else refused like any malformed name. Throws Error naming the field
// ("start.clip", "keys[2].clip").
void resolve_plan_clips(const ClipRoots& roots, bool allow_absolute, KeysFile* plan);

}  // namespace mib

#endif  // MIB_AUTHORING_CLIP_ROOTS_H_
