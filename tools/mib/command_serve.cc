// `mib serve`: the authoring tool in the browser. Serves the page and its JSON API on a local
// port until interrupted (Ctrl-C or SIGTERM).
//
//   mib serve --model models/bandai-namco.mib --data examples [--port 8080] [--host 127.0.0.1]
//
// docs/authoring_tool.md describes the page and the API.
#include <pthread.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "mib/authoring/clip_roots.h"
#include "mib/offline/error.h"
#include "mib/runtime/model.h"
#include "mib/server/authoring_api.h"
#include "mib/server/http_server.h"
#include "mib/server/request_checks.h"

namespace mib::cli {
namespace {

struct ServeCommandOptions {
  std::string model;
  std::vector<std::string> data;
  std::string host = "127.0.0.1";
  int port = 8080;
  bool verbose = false;
};

// Stops `server` on SIGINT or SIGTERM. The signals are blocked in every thread (those httplib
// starts inherit the mask) and taken by one thread with sigwait, so stopping runs outside a signal
// handler.
class SignalStop {
 public:
  explicit SignalStop(AuthoringServer* server) {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
    thread_ = std::thread([this, server] {
      int signal = 0;
      sigwait(&signals_, &signal);
      signalled_ = signal;
      server->stop();
    });
  }
  ~SignalStop() {
    // Wakes the thread when the server ended for another reason.
    if (signalled_ == 0) pthread_kill(thread_.native_handle(), SIGTERM);
    thread_.join();
  }
  int signalled() const { return signalled_; }

 private:
  sigset_t signals_;
  std::atomic<int> signalled_{0};
  std::thread thread_;
};

void run_serve(const ServeCommandOptions& o) {
  if (o.host.empty()) throw Error("--host must not be empty");
  ClipRoots roots(o.data);
  RuntimeModel model;
  std::string error;
  if (!read_model(o.model, &model, &error)) throw Error(error);
  const size_t clips = roots.list().size();

  AuthoringApi api(model, std::filesystem::path(o.model).filename().string(), std::move(roots));
  ServeOptions options;
  options.host = o.host;
  options.port = o.port;
  std::mutex log_mutex;
  if (o.verbose) {
    options.on_request = [&log_mutex](const std::string& method, const std::string& target,
                                      int status) {
      std::lock_guard<std::mutex> lock(log_mutex);
      std::printf("%s %s %d\n", method.c_str(), target.c_str(), status);
      std::fflush(stdout);
    };
  }
  AuthoringServer server(&api, options);
  const int port = server.bind();
  SignalStop stop(&server);
  // Writes to a closed connection must fail, not end the process.
  std::signal(SIGPIPE, SIG_IGN);

  const std::string host = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
  std::string folders;
  for (const std::string& folder : o.data) folders += (folders.empty() ? "" : ", ") + folder;
  std::printf("mib serve: %s, %zu clip%s in %s; open http://%s:%d/ (Ctrl-C stops)\n",
              o.model.c_str(), clips, clips == 1 ? "" : "s", folders.c_str(), host.c_str(), port);
  if (!is_loopback_host(o.host)) {
    std::printf(
        "mib serve: warning: %s is reachable from other machines, and the tool has no "
        "authentication\n",
        o.host.c_str());
  }
  std::fflush(stdout);
  server.run();
  if (stop.signalled() != 0) std::printf("mib serve: stopped\n");
}

}  // namespace

void register_serve_command(CLI::App& app) {
  auto options = std::make_shared<ServeCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "serve", "The authoring tool in the browser: compose keyframes, in-between, play, export");
  command->add_option("--model", options->model, "Model file (.mib) from mib train")->required();
  command
      ->add_option("--data", options->data,
                   "Data folder(s) whose BVH clips (searched recursively) the tool offers; clip "
                   "names are relative to them")
      ->required();
  command->add_option("--port", options->port, "TCP port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  command
      ->add_option("--host", options->host,
                   "Address to listen on (default: this machine only; another address lets other "
                   "machines in)")
      ->capture_default_str();
  command->add_flag("-v,--verbose", options->verbose, "Print every request");
  command->footer(
      "Examples:\n"
      "  mib serve --model models/bandai-namco.mib --data examples\n"
      "  mib serve --model my.mib --data mocap/ --data more/ --port 9000\n"
      "Then open the printed address in a browser. docs/authoring_tool.md describes the page "
      "and its API.");
  command->callback([options] { run_serve(*options); });
}

}  // namespace mib::cli
