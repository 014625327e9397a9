#include "service/http/auth.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <random>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace vsl::service {

namespace {

bool loopback(const sockaddr* sa) {
    if (sa->sa_family == AF_INET)
        return (ntohl(reinterpret_cast<const sockaddr_in*>(sa)->sin_addr.s_addr) >> 24) == 127;
    if (sa->sa_family != AF_INET6) return false;
    const in6_addr& a = reinterpret_cast<const sockaddr_in6*>(sa)->sin6_addr;
    return IN6_IS_ADDR_LOOPBACK(&a) || (IN6_IS_ADDR_V4MAPPED(&a) && a.s6_addr[12] == 127);
}

/// Whether every address of `host` is loopback; false when it resolves to none.
bool resolves_to_loopback(const std::string& host, int flags) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = flags;
    addrinfo* list = nullptr;
    if (::getaddrinfo(host.c_str(), nullptr, &hints, &list) != 0 || !list) return false;
    bool all = true;
    for (const addrinfo* a = list; a; a = a->ai_next) all = all && loopback(a->ai_addr);
    ::freeaddrinfo(list);
    return all;
}

std::string unbracket(const std::string& host) {
    return host.size() > 2 && host.front() == '[' && host.back() == ']'
               ? host.substr(1, host.size() - 2)
               : host;
}

} // namespace

bool is_loopback_host(const std::string& host) {
    return !host.empty() && resolves_to_loopback(unbracket(host), AI_PASSIVE);
}

bool is_loopback_address(const std::string& text) {
    return !text.empty() && resolves_to_loopback(unbracket(text), AI_NUMERICHOST);
}

std::string token_path(const std::string& db_path) {
    return db_path + ".token";
}

std::string random_hex(std::size_t bytes) {
    std::string raw(bytes, '\0');
    std::ifstream urandom("/dev/urandom", std::ios::binary);
    if (!urandom.read(raw.data(), static_cast<std::streamsize>(bytes))) {
        std::random_device rd; // fallback; also non-deterministic on Linux
        for (char& c : raw) c = static_cast<char>(rd());
    }
    static constexpr char digits[] = "0123456789abcdef";
    std::string hex;
    for (unsigned char c : raw) {
        hex += digits[c >> 4];
        hex += digits[c & 15];
    }
    return hex;
}

namespace {

std::string read_token(const std::string& path) {
    std::ifstream in(path);
    std::string token;
    std::getline(in, token);
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back())))
        token.pop_back();
    return token;
}

} // namespace

std::string load_or_create_token(const std::string& path) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd >= 0) {
        const std::string token = random_hex(32);
        const std::string line = token + "\n";
        const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
        ::close(fd);
        if (!ok) throw std::runtime_error("cannot write the token file " + path);
        return token;
    }
    if (errno != EEXIST)
        throw std::runtime_error("cannot create the token file " + path + ": " +
                                 std::strerror(errno));
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && (st.st_mode & 0777) != 0600) ::chmod(path.c_str(), 0600);
    const std::string token = read_token(path);
    if (token.size() < 16)
        throw std::runtime_error("the token file " + path +
                                 " holds no usable token (delete it to make a new one)");
    return token;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
    unsigned diff = a.size() == b.size() ? 0u : 1u;
    for (std::size_t i = 0; i < a.size(); ++i)
        diff |= static_cast<unsigned char>(a[i]) ^
                static_cast<unsigned char>(b.empty() ? 0 : b[i % b.size()]);
    return diff == 0;
}

} // namespace vsl::service
