#pragma once
// The running service of `vsl serve` and `vsl demo`: the store migrated, the bearer token, the
// supervisor of worker processes, the Slurm executor when asked for, the API and its HTTP server,
// started in that order (the port is bound before any worker starts) and stopped in reverse.
#include "apps/vsl/args.hpp"
#include "service/http/api.hpp"
#include "service/http/http_server.hpp"
#include "service/queue/adaptive_campaigns.hpp"
#include "service/queue/supervisor.hpp"
#include "service/slurm/slurm_executor.hpp"

#include <memory>
#include <optional>
#include <string>

namespace vsl::cli {

/// The running service of `serve` and `demo`.
struct Service {
    std::string db_path;
    std::string host;
    std::optional<std::string> token;
    std::unique_ptr<service::Supervisor> supervisor;
    std::unique_ptr<service::SlurmExecutor> slurm;
    std::unique_ptr<service::CampaignDriver> driver; ///< queues adaptive campaigns' next batches
    std::unique_ptr<service::Api> api;
    std::unique_ptr<service::HttpServer> http;
    int port = 0;

    explicit Service(const Args& a, int default_port);

    void stop();

    std::string client_host() const {
        return host == "0.0.0.0" ? "127.0.0.1" : host == "::" ? "::1" : host;
    }
};

} // namespace vsl::cli
