#include "service/slurm/slurm.hpp"

#include <sstream>

namespace vsl::service {

namespace {

std::string first_word(std::string_view s) {
    const std::size_t begin = s.find_first_not_of(' ');
    if (begin == std::string_view::npos) return {};
    const std::size_t end = s.find(' ', begin);
    return std::string(s.substr(begin, end == std::string_view::npos ? end : end - begin));
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string item;
    std::istringstream in(s);
    while (std::getline(in, item, sep)) out.push_back(item);
    if (!s.empty() && s.back() == sep) out.emplace_back();
    return out;
}

} // namespace

TaskPhase task_phase(std::string_view state) {
    const std::string s = first_word(state);
    for (const char* w : {"PENDING", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD", "RESV_DEL_HOLD",
                          "CONFIGURING", "RESIZING"})
        if (s == w) return TaskPhase::waiting;
    for (const char* r :
         {"RUNNING", "COMPLETING", "SUSPENDED", "STOPPED", "SIGNALING", "STAGE_OUT"})
        if (s == r) return TaskPhase::running;
    if (s == "COMPLETED") return TaskPhase::completed;
    for (const char* f : {"TIMEOUT", "OUT_OF_MEMORY", "DEADLINE", "SPECIAL_EXIT"})
        if (s == f) return TaskPhase::fatal;
    if (s == "CANCELLED" || s == "REVOKED") return TaskPhase::cancelled;
    return TaskPhase::transient; // FAILED, NODE_FAIL, PREEMPTED, BOOT_FAIL, and what is new
}

std::vector<std::string> sbatch_command(const SlurmSettings& s, const std::filesystem::path& script,
                                        std::size_t tasks, const std::filesystem::path& log_dir,
                                        const std::filesystem::path& work_dir) {
    std::vector<std::string> c = {
        "sbatch", "--parsable", "--job-name=" + s.job_name,
        "--array=0-" + std::to_string(tasks - 1),
        // back in the queue after a node failure or pre-emption
        "--requeue",
        // a requeued task adds to its log instead of erasing it
        "--open-mode=append", "--output=" + (log_dir / "%A_%a.log").string(),
        "--chdir=" + work_dir.string(), "--cpus-per-task=" + std::to_string(s.cpus_per_task)};
    if (!s.time_limit.empty()) c.push_back("--time=" + s.time_limit);
    if (!s.partition.empty()) c.push_back("--partition=" + s.partition);
    if (!s.account.empty()) c.push_back("--account=" + s.account);
    c.insert(c.end(), s.extra_args.begin(), s.extra_args.end());
    c.push_back(script.string());
    return c;
}

std::optional<std::string> parse_sbatch_job_id(const std::string& out) {
    std::string id = out.substr(0, out.find_first_of(";\n"));
    while (!id.empty() && (id.back() == ' ' || id.back() == '\r')) id.pop_back();
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    return id;
}

std::vector<std::string> squeue_command(const std::string& job_name) {
    return {"squeue",       "--noheader",         "--array",
            "--states=all", "--name=" + job_name, "--format=%i|%T|%r|%N"};
}

std::vector<SlurmTask> parse_squeue(const std::string& out) {
    std::vector<SlurmTask> tasks;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        const auto f = split(line, '|');
        // "4711_[3-9]" is a part of an array not yet split into tasks: nothing ran there.
        if (f.size() < 4 || f[0].find('_') == std::string::npos || f[0].find('[') != f[0].npos)
            continue;
        tasks.push_back({f[0], f[1], f[2] == "None" ? "" : f[2], f[3]});
    }
    return tasks;
}

std::vector<std::string> scontrol_show_command(const std::string& task_id) {
    return {"scontrol", "-o", "show", "job", task_id};
}

std::map<std::string, std::string> parse_scontrol_record(const std::string& out) {
    std::map<std::string, std::string> fields;
    std::istringstream in(out.substr(0, out.find('\n')));
    std::string token;
    while (in >> token) {
        const std::size_t eq = token.find('=');
        if (eq != std::string::npos && eq > 0) fields[token.substr(0, eq)] = token.substr(eq + 1);
    }
    return fields;
}

std::vector<std::string> sacct_command(const std::string& task_id) {
    return {"sacct", "--parsable2", "--noheader", "--jobs=" + task_id,
            "--format=JobID,State,ExitCode"};
}

std::optional<std::pair<std::string, std::string>> parse_sacct(const std::string& out,
                                                               const std::string& task_id) {
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        const auto f = split(line, '|');
        if (f.size() >= 3 && f[0] == task_id) return std::make_pair(f[1], f[2]);
    }
    return std::nullopt;
}

std::vector<std::string> scancel_command(const std::string& task_id) {
    return {"scancel", task_id};
}

std::string shell_quote(const std::string& text) {
    std::string q = "'";
    for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string batch_script(const std::filesystem::path& vsl, const std::filesystem::path& list) {
    return "#!/bin/sh\n"
           "# A task of a vsl job array: runs one job from its folder on the shared storage.\n"
           "# Written by the vsl service's Slurm executor; see the README, section Slurm.\n"
           "dir=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " +
           shell_quote(list.string()) +
           ")\n"
           "[ -n \"$dir\" ] || { echo \"vsl: no job folder for task $SLURM_ARRAY_TASK_ID\" >&2; "
           "exit 2; }\n"
           // exec: the task is the batch step itself, so Slurm's signals reach it directly
           "exec " +
           shell_quote(vsl.string()) + " task \"$dir\"\n";
}

} // namespace vsl::service
