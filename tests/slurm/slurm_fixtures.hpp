#pragma once
// A live service whose jobs may run on the real Slurm of this machine: API + HTTP server on
// loopback, local `vsl worker` processes, and the Slurm executor with its shared folder in a
// temporary folder (one node: /tmp is shared with itself).
#include "service_fixtures.hpp"

#include "service/slurm/command.hpp"
#include "service/slurm/job_folder.hpp"
#include "service/slurm/slurm_executor.hpp"

#include <cstring>
#include <fstream>

namespace vsl::service::test {

class SlurmService {
  public:
    explicit SlurmService(int local_workers = 1,
                          std::chrono::milliseconds settle = std::chrono::milliseconds(5000))
        : db_path_(dir_.file("vsl.db")), root_(dir_.path() / "shared") {
        { db::Store create(db_path_); }
        SupervisorOptions so;
        so.db_path = db_path_;
        so.workers = local_workers;
        so.executable = vsl_binary();
        supervisor_ = std::make_unique<Supervisor>(so);
        SlurmExecutorOptions eo;
        eo.db_path = db_path_;
        eo.root = root_;
        eo.vsl_binary = vsl_binary();
        eo.poll_interval = std::chrono::milliseconds(250);
        eo.settle = settle;
        eo.slurm.time_limit = "10:00";
        executor_ = std::make_unique<SlurmExecutor>(eo);
        ApiOptions ao;
        ao.db_path = db_path_;
        ao.executors = {"local", "slurm"};
        ao.default_executor = "slurm";
        ao.slurm_status = [e = executor_.get()] { return e->status(); };
        api_ = std::make_unique<Api>(ao);
        http_ = serve_on_loopback(*api_);
        supervisor_->start();
        executor_->start();
        driver_ = std::make_unique<CampaignDriver>(
            CampaignDriverOptions{.db_path = db_path_, .poll = std::chrono::milliseconds(250)});
        driver_->start();
    }
    ~SlurmService() {
        http_->stop();
        driver_->stop();
        executor_->stop();
        supervisor_->stop();
        // leave nothing of this test in the queue
        run_command({"scancel", "--name=" + job_name()});
    }
    Client client() const { return Client("127.0.0.1", http_->port()); }
    const std::string& db_path() const { return db_path_; }
    db::Store store() const { return db::Store(db_path_); }
    JobFolder folder(std::int64_t id) const { return JobFolder::of_job(root_, id); }
    std::string job_name() const { return default_job_name(root_); }
    /// POSTs a spec for `executor`; REQUIREs 201; returns the id.
    std::int64_t submit(const json& spec, const std::string& executor) {
        Client c = client();
        const Reply r = c.post("/api/jobs?executor=" + executor, spec.dump());
        INFO(r.text);
        REQUIRE(r.status == 201);
        return r.body.at("id").get<std::int64_t>();
    }

  private:
    TempDir dir_;
    std::string db_path_;
    std::filesystem::path root_;
    std::unique_ptr<Supervisor> supervisor_;
    std::unique_ptr<SlurmExecutor> executor_;
    std::unique_ptr<CampaignDriver> driver_;
    std::unique_ptr<Api> api_;
    std::unique_ptr<HttpServer> http_;
};

/// The pid in the last line of a job folder's starts file ("host:pid ms"); 0 when none.
inline pid_t last_task_pid(const JobFolder& folder) {
    std::ifstream in(folder.starts());
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    const auto colon = last.find(':'), space = last.find(' ');
    if (colon == std::string::npos || space == std::string::npos) return 0;
    return static_cast<pid_t>(std::stol(last.substr(colon + 1, space - colon - 1)));
}

/// The lines of a job folder's starts file: "host:pid unix_ms fresh|resumed", one per task start.
inline std::vector<std::string> start_lines(const JobFolder& folder) {
    std::ifstream in(folder.starts());
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) lines.push_back(line);
    return lines;
}

/// Two starts: the first from scratch, the second from the checkpoint the first left.
inline void check_resumed_once(const JobFolder& folder) {
    const auto lines = start_lines(folder);
    REQUIRE(lines.size() == 2);
    CHECK(lines[0].find(" fresh") != std::string::npos);
    CHECK(lines[1].find(" resumed") != std::string::npos);
}

} // namespace vsl::service::test
