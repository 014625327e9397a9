// The bearer token file and the loopback rule.
#include "service/http/auth.hpp"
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
