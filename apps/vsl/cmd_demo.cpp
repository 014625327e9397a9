// `vsl demo`: the service started as `serve` does, then its own HTTP client submits a small
// drained test, follows it with a progress bar and prints its q-eps1 curve.
#include "analysis/text_plot.hpp"
#include "apps/vsl/commands.hpp"
#include "apps/vsl/progress.hpp"
#include "apps/vsl/service_wiring.hpp"
#include "apps/vsl/signals.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <cstdio>

namespace vsl::cli {

namespace {

using nlohmann::json;
using namespace vsl::analysis;

/// Pulls a JSON answer; throws with the API's message on an error status.
json api_get(httplib::Client& cli, const std::string& path) {
    auto res = cli.Get(path.c_str());
    if (!res) throw std::runtime_error("GET " + path + ": " + httplib::to_string(res.error()));
    json j = json::parse(res->body);
    if (res->status >= 400)
        throw std::runtime_error("GET " + path + ": " + j["error"]["message"].get<std::string>());
    return j;
}

} // namespace

int cmd_demo(const Args& a) {
    SignalWaiter signals;
    Service service(a, 8080);
    // the demo's own polling would bury its progress bar in the access log: quiet until done
    auto access = spdlog::get("access");
    if (access) access->set_level(spdlog::level::off);
    httplib::Client cli(service.client_host(), service.port);
    cli.set_read_timeout(std::chrono::seconds(30));
    if (service.token) cli.set_bearer_token_auth(service.token->c_str());
    int rc = 0;
    try {
        auto res = cli.Post("/api/jobs", demo_spec_json(), "application/json");
        if (!res) throw std::runtime_error("POST /api/jobs: " + httplib::to_string(res.error()));
        const json posted = json::parse(res->body);
        if (res->status != 201)
            throw std::runtime_error("POST /api/jobs: " + posted["error"]["message"].dump());
        const std::int64_t id = posted["id"];
        std::fprintf(stderr,
                     "vsl demo: submitted a small drained triaxial test (500 spheres, p0 = 300 "
                     "kPa) as job %lld: POST http://%s:%d/api/jobs\n",
                     static_cast<long long>(id), service.client_host().c_str(), service.port);
        ProgressPrinter bar("job " + std::to_string(id));
        json job;
        while (true) {
            job = api_get(cli, "/api/jobs/" + std::to_string(id));
            const std::string state = job["state"];
            bar.update(job["progress"].get<double>(),
                       job["eta_s"].is_null() ? -1.0 : job["eta_s"].get<double>(),
                       state == "running" ? job["stage"].get<std::string>() : state);
            if (state != "queued" && state != "running") break;
            if (signals.wait_for(std::chrono::milliseconds(500))) break;
        }
        bar.done();
        if (signals.signalled()) {
            service.stop();
            return 130;
        }
        if (job["state"] != "done") {
            std::fprintf(stderr, "vsl demo: job %lld %s: %s\n", static_cast<long long>(id),
                         job["state"].get<std::string>().c_str(),
                         job["error"].is_null() ? "" : job["error"].get<std::string>().c_str());
            rc = 1;
        } else {
            const std::string url =
                "/api/jobs/" + std::to_string(id) + "/series?name=main&x=eps1&y=q_kPa";
            const json s = api_get(cli, url);
            std::vector<double> eps = s["data"][0], q = s["data"][1];
            for (double& e : eps) e *= 100; // percent reads better
            std::printf("\nq-eps1 curve of job %lld (GET %s):\n\n", static_cast<long long>(id),
                        url.c_str());
            std::printf("%s\n", plot_curve(eps, q, "eps1 [%]", "q [kPa]").c_str());
            std::printf("  %10s  %10s\n", "eps1 [%]", "q [kPa]");
            const std::size_t step = std::max<std::size_t>(1, eps.size() / 12);
            for (std::size_t i = 0; i < eps.size(); i += step)
                std::printf("  %10.3f  %10.2f\n", eps[i], q[i]);
            if (eps.size() > 1 && (eps.size() - 1) % step != 0)
                std::printf("  %10.3f  %10.2f\n", eps.back(), q.back());
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vsl demo: %s\n", e.what());
        rc = 1;
    }
    if (access) access->set_level(spdlog::level::info);
    if (!a.has("no-serve")) {
        std::fprintf(stderr,
                     "\nvsl demo: still serving at http://%s:%d (API: /api/openapi.json); "
                     "Ctrl-C stops\n",
                     service.client_host().c_str(), service.port);
        signals.wait();
    }
    service.stop();
    return rc;
}

std::string demo_spec_json() {
    return R"({"kind":"drained","name":"demo drained test",)"
           R"("sample":{"generate":{"spheres":500,"seed":1,"target_porosity":0.38,"p0_kPa":300,)"
           R"("numerics":{"inertial_number":0.01,"density_scale":100}}},)"
           R"("axial_strain_max":0.05,"numerics":{"inertial_number":0.005,"records":60}})";
}

} // namespace vsl::cli
