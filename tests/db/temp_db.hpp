#pragma once
// A fresh database file path for one test, removed (with its -wal and -shm) afterwards.

#include <atomic>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace vsl::db::test {

class TempDb {
  public:
    TempDb() {
        static std::atomic<int> counter{0};
        path_ =
            (std::filesystem::temp_directory_path() / ("vsl_db_test_" + std::to_string(::getpid()) +
                                                       "_" + std::to_string(counter++) + ".db"))
                .string();
        remove_files();
    }
    ~TempDb() { remove_files(); }
    TempDb(const TempDb&) = delete;
    TempDb& operator=(const TempDb&) = delete;

    const std::string& path() const { return path_; }

  private:
    void remove_files() {
        std::error_code ec;
        for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
            std::filesystem::remove(path_ + suffix, ec);
        }
    }
    std::string path_;
};

} // namespace vsl::db::test
