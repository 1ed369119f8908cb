// The subcommands of the `mib` tool. Each lives in its own command_*.cc file and registers itself
// on the application; its callback throws mib::Error for user errors (exit 1).
#ifndef MIB_TOOLS_MIB_COMMANDS_H_
#define MIB_TOOLS_MIB_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace mib::cli {

void register_inspect_command(CLI::App& app);
void register_convert_command(CLI::App& app);
void register_eval_command(CLI::App& app);
void register_generate_command(CLI::App& app);
void register_serve_command(CLI::App& app);
void register_bench_command(CLI::App& app);
#ifdef MIB_HAVE_TRAINING
void register_train_phases_command(CLI::App& app);
void register_phases_command(CLI::App& app);
void register_train_command(CLI::App& app);
void register_train_delta_command(CLI::App& app);
void register_bench_train_command(CLI::App& app);
#endif
void register_combine_delta_command(CLI::App& app);
void register_contact_phases_command(CLI::App& app);
void register_plot_phases_command(CLI::App& app);
void register_prepare_command(CLI::App& app);

}  // namespace mib::cli

#endif  // MIB_TOOLS_MIB_COMMANDS_H_
