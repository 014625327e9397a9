#pragma once
// cpp-httplib's server with its connections taken out of its hands: Debian's compiled
// libcpp-httplib.so.0.11 listens with a backlog of 5, sets SO_REUSEPORT, and gives every
// connection a request thread from accept to close, so 32 clients that send a header line
// every 2 s take all 32 threads. Here a connection waits in one poll() thread (the gate) until
// its request head is complete, within head_timeout, and only then takes a request thread for
// that one request (its body within request_timeout); between requests of a kept-alive
// connection it waits in the gate again. Only http_server.cpp includes this (httplib stays at
// the edge).
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vsl::service {

struct GateOptions {
    int request_threads = 32;          ///< half for reads, half for writes
    std::size_t max_connections = 512; ///< beyond this a new connection gets a 503 and is closed
    std::size_t max_head_bytes = 16 << 10;            ///< request line and headers
    std::chrono::milliseconds head_timeout{5000};     ///< a request head, or an idle keep-alive
    std::chrono::milliseconds request_timeout{60000}; ///< its body read and its answer written
    std::size_t keep_alive_requests = 100;            ///< requests of one connection
    int backlog = 1024;
};

class GatedServer : public httplib::Server {
  public:
    explicit GatedServer(GateOptions options);
    ~GatedServer() override;
    GatedServer(const GatedServer&) = delete;
    GatedServer& operator=(const GatedServer&) = delete;

    /// Binds without SO_REUSEPORT (a port in use fails) and listens with options.backlog.
    /// Returns the port, or -1 when it cannot bind.
    int bind_exclusive(const std::string& host, int port);
    /// The bound address's family and bytes are loopback (127.0.0.0/8, ::1, ::ffff:127.x).
    bool bound_to_loopback() const;
    /// Stops accepting, closes the waiting connections and joins the request threads.
    void shut_down();
    std::size_t open_connections() const noexcept { return open_.load(); }

    struct Connection;

  private:
    bool process_and_close_socket(socket_t sock) override;
    void gate_loop();
    void hand_back(std::shared_ptr<Connection> c); ///< to the gate, between requests
    void serve(std::shared_ptr<Connection> c);     ///< one request, on a request thread

    GateOptions options_;
    std::atomic<std::size_t> open_{0};
    /// Request threads for reads (GET, HEAD) and for the rest: writes wait for each other
    /// (SQLite has one writer), and so never hold the threads a read needs.
    std::unique_ptr<httplib::ThreadPool> readers_, writers_;
    int wake_[2] = {-1, -1}; ///< a pipe that interrupts the gate's poll()
    std::mutex mutex_;
    std::vector<std::shared_ptr<Connection>> inbox_; ///< new and returned, for the gate
    bool stopping_ = false;
    std::thread gate_;
};

} // namespace vsl::service
