#pragma once
// A fresh directory per test, removed with everything in it at the end, plus the special files that
// hostile-input tests feed to readers (a FIFO, a symlink loop).
#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

namespace avin::test
{
    class TempDir
    {
    public:
        explicit TempDir(const std::string &tag = "avin_test")
        {
            static std::atomic<int> counter{0};
            path_ = std::filesystem::temp_directory_path() /
                    (tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
            std::filesystem::remove_all(path_);
            std::filesystem::create_directories(path_);
        }
        ~TempDir()
        {
            std::error_code ec;
            std::filesystem::remove_all(path_, ec);
        }
        TempDir(const TempDir &) = delete;
        TempDir &operator=(const TempDir &) = delete;

        std::string file(const std::string &name) const
        {
            return (path_ / name).string();
        }
        std::string write(const std::string &name, const std::string &bytes) const
        {
            std::ofstream(file(name), std::ios::binary) << bytes;
            return file(name);
        }
        /** A FIFO nobody writes to: a reader that opens it blocking would wait forever. */
        std::string fifo(const std::string &name) const
        {
            ::mkfifo(file(name).c_str(), 0600);
            return file(name);
        }
        /** A symlink that points at itself. */
        std::string symlinkLoop(const std::string &name) const
        {
            std::filesystem::create_symlink(file(name), file(name));
            return file(name);
        }
        std::string subdir(const std::string &name) const
        {
            std::filesystem::create_directories(path_ / name);
            return file(name);
        }

    private:
        std::filesystem::path path_;
    };
}  // namespace avin::test
