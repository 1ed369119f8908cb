// mib: motion in-betweening with phase manifolds. Command-line entry point.
//
// Exit codes: 0 success, 1 user error (bad input, with a message), 2 internal error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.h"
#include "mib/offline/error.h"

int main(int argc, char** argv) {
  CLI::App app{"mib: motion in-betweening with phase manifolds", "mib"};
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  mib inspect clip.bvh\n"
      "  mib convert clip.bvh -o clip.glb\n"
      "  mib eval --train train/ --test test/ --baseline interp --report report.md\n"
      "  mib bench --paper-size --json bench.json\n"
      "  mib serve --model models/bandai-namco.mib --data examples\n"
#ifdef MIB_HAVE_TRAINING
      "  mib train-phases --profile profiles/lafan1.json --data lafan1/ --out pae.pt\n"
      "  mib phases --model pae.pt --data lafan1/ --out phases/\n"
      "  mib train --dataset lafan1.mibdata --out lafan1.mib\n"
#endif
      "  mib contact-phases --profile profiles/lafan1.json --data lafan1/ --out phases-contact/\n"
      "  mib plot-phases --phases phases-contact/walk4_subject1.phases -o walk.svg\n"
      "  mib prepare --profile profiles/lafan1.json --data lafan1/ --split train --phases none \\\n"
      "              --out lafan1.mibdata\n"
      "Run 'mib COMMAND --help' for a command's options.");
  mib::cli::register_inspect_command(app);
  mib::cli::register_convert_command(app);
  mib::cli::register_eval_command(app);
  mib::cli::register_generate_command(app);
  mib::cli::register_serve_command(app);
  mib::cli::register_bench_command(app);
#ifdef MIB_HAVE_TRAINING
  mib::cli::register_train_phases_command(app);
  mib::cli::register_phases_command(app);
  mib::cli::register_train_command(app);
  mib::cli::register_train_delta_command(app);
  mib::cli::register_bench_train_command(app);
#endif
  mib::cli::register_combine_delta_command(app);
  mib::cli::register_contact_phases_command(app);
  mib::cli::register_plot_phases_command(app);
  mib::cli::register_prepare_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and returns 0; every other parse error is a user error.
    const int code = app.exit(e);
    return code == 0 ? 0 : 1;
  } catch (const mib::Error& e) {
    std::fprintf(stderr, "mib: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mib: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
