#include "mib/eval/progress.h"

#include <fmt/core.h>

#include <cmath>

namespace mib::eval {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const long long s = std::llround(seconds);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
}

ProgressLine::ProgressLine(std::FILE* stream, bool interactive, double log_interval_s)
    : stream_(stream), interactive_(interactive), log_interval_s_(log_interval_s) {
  stage_start_ = last_print_ = Clock::now();
}

void ProgressLine::start(const std::string& stage) {
  finish();
  stage_start_ = last_print_ = Clock::now();
  stage_ = stage;
}

void ProgressLine::update(const std::string& label, long long done, long long total,
                          const char* unit) {
  const Clock::time_point now = Clock::now();
  const double since_print = std::chrono::duration<double>(now - last_print_).count();
  const bool last = done >= total;
  const double interval = interactive_ ? 0.1 : log_interval_s_;
  // A stage shorter than the interval prints only its final line.
  if (!last && since_print < interval) return;
  const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0.0 ? static_cast<double>(total - done) / rate : NAN;
  last_line_ = fmt::format(
      "mib: {}{}{} {}/{} {} ({:.0f} %), {:.0f} {}/s, {} {}", stage_,
      stage_.empty() || label.empty() ? "" : " ", label, done, total, unit,
      total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0, rate,
      unit, last ? "took" : "ETA", format_duration(last ? elapsed : eta));
  if (interactive_) {
    std::fprintf(stream_, "\r\033[K%s", last_line_.c_str());
    line_open_ = true;
  } else {
    std::fprintf(stream_, "%s\n", last_line_.c_str());
  }
  std::fflush(stream_);
  last_print_ = now;
}

void ProgressLine::finish() {
  if (line_open_) {
    std::fprintf(stream_, "\n");
    std::fflush(stream_);
    line_open_ = false;
  }
}

}  // namespace mib::eval
