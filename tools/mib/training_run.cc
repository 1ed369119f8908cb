#include "training_run.h"

#include <atomic>
#include <csignal>
#include <ctime>
#include <filesystem>

#include "mib/offline/error.h"

namespace mib::cli {

void check_training_output(const std::string& out, bool resume, bool force) {
  namespace fs = std::filesystem;
  if (resume && force) throw Error("--resume and --force exclude each other");
  const fs::path path(out);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) {
    throw Error(out + ": the folder " + folder.string() + " does not exist");
  }
  if (fs::is_directory(path)) throw Error(out + ": is a folder; give a file name");
}

RunLog::RunLog(const std::string& path) : stream_(path, std::ios::app) {
  if (!stream_) throw Error(path + ": cannot open the log for writing");
}

void RunLog::line(const std::string& text, const std::string& prefix) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  raw(prefix + stamp + "  " + text);
}

void RunLog::raw(const std::string& text) {
  stream_ << text << '\n';
  stream_.flush();
}

namespace {

std::atomic<int> g_stop_signal{0};

extern "C" void request_stop(int signal) {
  g_stop_signal.store(signal);
  std::signal(signal, SIG_DFL);
}

}  // namespace

void catch_stop_signals() {
  g_stop_signal.store(0);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

int stop_signal() { return g_stop_signal.load(); }

void release_stop_signals() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace mib::cli
