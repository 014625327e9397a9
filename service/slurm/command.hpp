#pragma once
// Running a program and collecting its output: how the Slurm executor talks to Slurm (sbatch,
// squeue, scontrol, scancel, sacct). Behind a std::function so that tests replace Slurm by a
// script of answers.
#include <functional>
#include <string>
#include <vector>

namespace vsl::service {

struct CommandResult {
    int status = 0; ///< exit status; 127 when it could not be started, 128 + n for signal n
    std::string out;
    std::string err;
};

using CommandRunner = std::function<CommandResult(const std::vector<std::string>& argv)>;

/// Runs argv (argv[0] looked up in PATH) to its end, without a shell.
CommandResult run_command(const std::vector<std::string>& argv);

} // namespace vsl::service
