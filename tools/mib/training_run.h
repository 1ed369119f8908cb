// What `mib train-phases` and `mib train` share about a training run's files: checking the output
// path and the --resume / --force flags, and the run log appended beside the output.
#ifndef MIB_TOOLS_MIB_TRAINING_RUN_H_
#define MIB_TOOLS_MIB_TRAINING_RUN_H_

#include <fstream>
#include <string>

namespace mib::cli {

// Throws mib::Error when --resume and --force are both given, when the folder of `out` does not
// exist or when `out` is a folder.
void check_training_output(const std::string& out, bool resume, bool force);

// Appends lines to a log file, each flushed at once (a run may be killed at any time).
class RunLog {
 public:
  explicit RunLog(const std::string& path);
  // `prefix` + local time + two spaces + `text`.
  void line(const std::string& text, const std::string& prefix = "");
  // `text` as it is.
  void raw(const std::string& text);

 private:
  std::ofstream stream_;
};

// Ctrl-C and kill: the first SIGINT or SIGTERM after catch_stop_signals() asks for a stop
// (stop_signal() returns it, 0 before), a second one kills as usual.
void catch_stop_signals();
int stop_signal();
void release_stop_signals();

}  // namespace mib::cli

#endif  // MIB_TOOLS_MIB_TRAINING_RUN_H_
