#pragma once
// The HTTP edge: puts an Api on a socket (cpp-httplib, kept behind a pimpl), serves web/ as
// static files at / when that folder exists, writes the access log (spdlog logger "access"),
// answers oversized bodies and any unrouted failure in the one error shape.
#include "service/http/api.hpp"

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

namespace vsl::service {

struct ServerOptions {
    std::string host = "127.0.0.1";
    int port = 8080;       ///< 0: any free port (see HttpServer::port)
    std::string web_dir{}; ///< static files at / when this folder exists
    std::size_t max_body_bytes = 64u << 20;
    int threads = 32;       ///< request threads (a connection takes one only while it is served)
    bool access_log = true; ///< one line per request on the "access" logger
    std::size_t max_connections = 512;                ///< open at once; more get a 503
    std::chrono::milliseconds head_timeout{5000};     ///< a request head, or a kept-alive idle wait
    std::chrono::milliseconds request_timeout{60000}; ///< a request's body and its answer
};

class HttpServer {
  public:
    HttpServer(const Api& api, ServerOptions options);
    ~HttpServer(); ///< stop()
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    /// Binds the socket (never shared: a port in use fails); throws std::runtime_error when it
    /// cannot. Returns the port.
    int bind();
    /// Serves on a background thread (binds first if needed); returns once it accepts.
    void start();
    void stop();
    int port() const noexcept;
    /// The bound socket's address is a loopback one (after bind()).
    bool bound_to_loopback() const;
    std::size_t open_connections() const noexcept;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace vsl::service
