// The motion files an evaluation reads: expanding FILES/DIRS arguments into BVH paths, naming each
// file's motion class, and reading many files on a few threads.
//
// Every clip read here has been made quaternion-continuous over its whole length
// (make_quaternions_continuous), as the LaFAN1 reference does on load, so that windows cut from it
// never jump between q and -q. The caller owns the returned clips.
#ifndef MIB_EVAL_EVAL_CLIPS_H_
#define MIB_EVAL_EVAL_CLIPS_H_

#include <functional>
#include <string>
#include <vector>

#include "mib/core/clip.h"

namespace mib::eval {

struct EvalClip {
  std::string path;
  std::string label;  // motion class ("walk", "dance", ...); empty when the name has no known form
  Clip clip;
};

// Each argument is a .bvh file or a folder searched recursively for *.bvh (case-insensitive). The
// result is sorted within each folder and keeps the arguments' order otherwise; a path named twice
// is kept once. Throws mib::Error for a path that does not exist or a folder without BVH files.
std::vector<std::string> expand_motion_inputs(const std::vector<std::string>& arguments);

// The motion class from the file name: Bandai Namco `dataset-N_{content}_{style}_{take}.bvh` gives
// content ("walk-turn-left"); LaFAN1 `{theme}{take}_subject{N}.bvh` gives the theme ("obstacles").
// Anything else gives "".
std::string motion_class_from_path(const std::string& path);

// Called after each file with (files done, files total); from the reading threads, serialised.
using ReadProgress = std::function<void(int done, int total)>;

// Reads every path (BVH) on `threads` threads, in the order given. Throws mib::Error naming the
// first file (in input order) that could not be read.
std::vector<EvalClip> read_eval_clips(const std::vector<std::string>& paths, int threads = 2,
                                      const ReadProgress& progress = {});

}  // namespace mib::eval

#endif  // MIB_EVAL_EVAL_CLIPS_H_
