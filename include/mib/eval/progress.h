// A progress line for long runs, on a stream (stderr): what is being done, how far, the rate and
// the time left. On a terminal it is redrawn in place at most 10 times a second; otherwise (a log
// file, CI) a full line is printed at most every `log_interval_s` seconds, so logs stay short.
#ifndef MIB_EVAL_PROGRESS_H_
#define MIB_EVAL_PROGRESS_H_

#include <chrono>
#include <cstdio>
#include <string>

namespace mib::eval {

class ProgressLine {
 public:
  // `interactive`: redraw in place (pass isatty(fileno(stream))).
  ProgressLine(std::FILE* stream, bool interactive, double log_interval_s = 5.0);

  // Starts timing a new stage (e.g. "reading test files"); its rate and ETA count from here.
  void start(const std::string& stage);
  // `label` adds detail to the stage ("n=30 interp"); `unit` names what is counted ("windows").
  void update(const std::string& label, long long done, long long total, const char* unit);
  // Ends the in-place line (prints the last state and a newline on a terminal).
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::FILE* stream_;
  bool interactive_;
  double log_interval_s_;
  Clock::time_point stage_start_;
  Clock::time_point last_print_;
  bool line_open_ = false;
  std::string stage_;
  std::string last_line_;
};

// "1m05s", "12s", "1h02m".
std::string format_duration(double seconds);

}  // namespace mib::eval

#endif  // MIB_EVAL_PROGRESS_H_
