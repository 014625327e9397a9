#include "apps/vsl/cli.hpp"

#include "apps/vsl/commands.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <string>

namespace vsl::cli {

namespace {

constexpr const char* usage_text = R"(vsl — virtual soil laboratory

usage:
  vsl run SPEC.json [--db PATH]        run one job here (progress on stderr), store it, print its id
  vsl show ID [--db PATH] [--csv SERIES [--columns a,b]] [--vtk DIR] [--packing FILE]
                                       a job's state and summary, or one series as CSV, or
                                       its sample as VTK files (each snapshot of its test and
                                       a .pvd series for ParaView) or as packing text
  vsl validate SPEC.json               check a spec: every problem, or the canonical spec
  vsl campaign CAMPAIGN.json [--db PATH] [--workers K] [--json FILE] [--svg FILE]
                                       queue a campaign (liquefaction curve, sweep, accuracy
                                       study, sample_target, calibration), run it here on K
                                       workers, print its table and regression or best fit;
                                       `vsl campaign show ID` prints a stored one
  vsl study stability [--full] [--no-steps] [--steps N] [--json FILE]
                                       stiff/extreme cases: each runs with a closed energy
                                       balance or stops with a named cause (reduced by default)
  vsl study accuracy [--full] [--cyclic] [--db PATH] [--workers K] [--json FILE] [--svg FILE]
                                       error against wall time of cheaper settings, against
                                       the seed scatter (reduced by default; stored as a
                                       campaign, served by `vsl serve`); --cyclic: the cyclic
                                       test's N_liq down the loading rate's ladder
  vsl study protocol [--full] [--cyclic] [--db PATH] [--workers K] [--json FILE] [--md FILE]
                                       the preparation's open choices, one at a time, for the
                                       dense and loose recipes over several draws: n0,
                                       connectivity, microstructure, the undrained response
                                       or with --cyclic the loose sample's N_liq (reduced by
                                       default; stored as a sweep campaign)
  vsl regress SUITE_DIR [--update] [--only NAME,...] [--threads N] [--report FILE]
                                       run a suite of reference scenes and compare them with
                                       their baselines: a table of every drift, exit 1 on drift,
                                       2 on a suite error; --update records the baselines
  vsl serve [--db PATH] [--host 127.0.0.1] [--port 8080] [--workers K] [--web DIR]
            [--progress-ms 1000] [--require-token] [--max-db-mb MB] [--no-idle-cores]
            [--executor local|slurm] [--slurm-dir DIR] [--slurm-partition P]
            [--slurm-account A] [--slurm-time T] [--slurm-cpus N] [--slurm-sbatch "OPTS"]
            [--slurm-vsl PATH]
                                       the batch service: REST API + K worker processes, and
                                       with --executor slurm (or any --slurm-*) jobs run as
                                       tasks of Slurm job arrays; a worker writes a running
                                       job's progress every --progress-ms; off loopback
                                       (or with --require-token) writes need the token, and
                                       the URL it prints once signs the page in;
                                       --max-db-mb caps the database (writes past it get 507);
                                       a job alone takes the idle cores (cores / running
                                       jobs threads) unless --no-idle-cores
  vsl demo [--db PATH] [--port 8080] [--workers K] [--no-serve]
                                       serve, submit a small drained test through the API,
                                       print its q-eps1 curve, keep serving (Ctrl-C stops)
  vsl worker --db PATH                 (internal) one worker process of `vsl serve`
  vsl task DIR                         (internal) one Slurm task: the job of a job folder

The database is one SQLite file, ./vsl.db unless --db says otherwise.
The service's API from Python: clients/python (pip install -e clients/python), docs/python.md.
)";

} // namespace

int cli_main(int argc, char** argv) {
    // logs go to stderr: stdout carries results (job ids, CSV, the demo's curve)
    spdlog::set_default_logger(spdlog::stderr_color_mt("vsl"));
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %l: %v");
    if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "help" ||
        std::string(argv[1]) == "-h") {
        std::fputs(usage_text, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const std::string cmd = argv[1];
    try {
        if (cmd == "run") return cmd_run(parse_args(argc, argv, 2, {"db"}, {}));
        if (cmd == "show")
            return cmd_show(
                parse_args(argc, argv, 2, {"db", "csv", "columns", "vtk", "packing"}, {}));
        if (cmd == "validate") return cmd_validate(parse_args(argc, argv, 2, {}, {}));
        if (cmd == "campaign")
            return cmd_campaign(parse_args(argc, argv, 2, {"db", "workers", "json", "svg"}, {}));
        if (cmd == "study")
            return cmd_study(parse_args(argc, argv, 2,
                                        {"json", "svg", "md", "db", "workers", "steps", "case"},
                                        {"full", "no-steps", "trials", "cyclic"}));
        if (cmd == "regress")
            return cmd_regress(
                parse_args(argc, argv, 2, {"only", "threads", "report"}, {"update"}));
        if (cmd == "serve")
            return cmd_serve(parse_args(argc, argv, 2,
                                        {"db", "host", "port", "workers", "web", "port-file",
                                         "progress-ms", "max-db-mb", "executor", "slurm-dir",
                                         "slurm-partition", "slurm-account", "slurm-time",
                                         "slurm-cpus", "slurm-sbatch", "slurm-vsl"},
                                        {"require-token", "no-idle-cores"}));
        if (cmd == "demo")
            return cmd_demo(parse_args(
                argc, argv, 2, {"db", "host", "port", "workers", "web", "port-file", "progress-ms"},
                {"no-serve"}));
        if (cmd == "task") return cmd_task(parse_args(argc, argv, 2, {}, {}));
        if (cmd == "worker")
            return cmd_worker(parse_args(argc, argv, 2,
                                         {"db", "name", "parent", "progress-ms", "max-db-mb"},
                                         {"exit-when-idle", "no-idle-cores"}));
        throw UsageError("unknown command '" + cmd + "'");
    } catch (const UsageError& e) {
        std::fprintf(stderr, "vsl: %s\n\n%s", e.what(), usage_text);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vsl: %s\n", e.what());
        return 1;
    }
}

} // namespace vsl::cli
