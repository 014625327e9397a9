// The bearer token file, the loopback rule and the request guard.
#include "service/http/auth.hpp"
#include "service/http/request_guard.hpp"
#include "service_fixtures.hpp"

#include <sys/stat.h>

using namespace vsl::service;

TEST_CASE("the token is made once, kept with mode 0600, and read back", "[service][auth]") {
    test::TempDir dir;
    const std::string path = token_path(dir.file("vsl.db"));
    CHECK(path == dir.file("vsl.db.token"));
    const std::string t1 = load_or_create_token(path);
    CHECK(t1.size() == 64);
    struct stat st {};
    REQUIRE(::stat(path.c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0600);
    CHECK(load_or_create_token(path) == t1);
    ::chmod(path.c_str(), 0644);
    CHECK(load_or_create_token(path) == t1);
    REQUIRE(::stat(path.c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0600); // mended
    test::TempDir other;
    CHECK(load_or_create_token(token_path(other.file("vsl.db"))) != t1);
}

TEST_CASE("loopback hosts", "[service][auth]") {
    CHECK(is_loopback_host("127.0.0.1"));
    CHECK(is_loopback_host("127.1.2.3"));
    CHECK(is_loopback_host("localhost"));
    CHECK(is_loopback_host("::1"));
    CHECK_FALSE(is_loopback_host("0.0.0.0"));
    CHECK_FALSE(is_loopback_host("192.168.1.4"));
    CHECK_FALSE(is_loopback_host("::"));
    // decided by the resolved address: a name that starts like one is not loopback
    CHECK_FALSE(is_loopback_host("127.evil.example"));
    CHECK_FALSE(is_loopback_host(""));
    CHECK(is_loopback_host("[::1]"));
    CHECK(is_loopback_address("::ffff:127.0.0.1"));
    CHECK_FALSE(is_loopback_address("localhost")); // a name, not an address
    CHECK(constant_time_equal("abc", "abc"));
    CHECK_FALSE(constant_time_equal("abc", "abd"));
    CHECK_FALSE(constant_time_equal("abc", "abcd"));
    CHECK_FALSE(constant_time_equal("", "a"));
}

TEST_CASE("the request guard: media types with parameters, origins, hosts, cookies",
          "[service][auth]") {
    Request r;
    r.headers["Content-Type"] = "Application/JSON; charset=utf-8";
    CHECK_NOTHROW(check_content_type(r, "application/json"));
    CHECK_THROWS_AS(check_content_type(r, "text/csv"), ApiError);
    r.headers.erase("Content-Type");
    CHECK_THROWS_AS(check_content_type(r, "application/json"), ApiError); // none given
    r.headers["Host"] = "127.0.0.1:8080";
    CHECK_NOTHROW(check_same_origin(r)); // no Origin: not a browser's cross-site request
    r.headers["Origin"] = "http://127.0.0.1:8080";
    CHECK_NOTHROW(check_same_origin(r));
    r.headers["Origin"] = "http://127.0.0.1:8081";
    CHECK_THROWS_AS(check_same_origin(r), ApiError);
    r.headers.erase("Origin");
    r.headers["Sec-Fetch-Site"] = "cross-site";
    CHECK_THROWS_AS(check_same_origin(r), ApiError);
    CHECK_NOTHROW(check_loopback_host_header(r));
    r.headers["Host"] = "[::1]:8080";
    CHECK_NOTHROW(check_loopback_host_header(r));
    r.headers["Host"] = "localhost";
    CHECK_NOTHROW(check_loopback_host_header(r));
    r.headers["Host"] = "127.0.0.1.evil.example:8080";
    CHECK_THROWS_AS(check_loopback_host_header(r), ApiError);
    r.headers["Cookie"] = "a=1; vsl_session=abc ;b=2";
    CHECK(cookie_value(r, "vsl_session") == "abc");
    CHECK(cookie_value(r, "b") == "2");
    CHECK_FALSE(cookie_value(r, "vsl"));
}
