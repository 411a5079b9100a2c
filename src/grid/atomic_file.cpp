#include "avin/grid/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <system_error>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "avin/grid/error.h"

namespace avin
{
    namespace
    {
        std::string errnoText(int err)
        {
            // std::error_code is thread-safe, unlike std::strerror.
            return std::error_code(err, std::generic_category()).message();
        }

        [[noreturn]] void fail(const std::string &path, const std::string &step, int err)
        {
            throw Error("cannot write '" + path + "': " + step + ": " + errnoText(err));
        }
    }  // namespace

    namespace
    {
        /** Removes `.<base>.tmp.<pid>.<n>` files in @p dir left by processes that no longer run (killed
         *  mid-write); a live writer's file is left alone. */
        void removeStaleTemporaries(const std::string &dir, const std::string &base)
        {
            const std::string prefix = "." + base + ".tmp.";
            DIR *d = ::opendir(dir.empty() ? "." : dir.c_str());
            if (!d)
                return;
            while (const dirent *e = ::readdir(d))
            {
                const std::string name = e->d_name;
                if (name.compare(0, prefix.size(), prefix) != 0)
                    continue;
                char *end = nullptr;
                const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
                if (pid <= 0 || *end != '.' || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)
                    continue;
                ::unlink((dir + name).c_str());
            }
            ::closedir(d);
        }

        /** Makes the rename durable (best effort: not every file system supports a directory fsync). */
        void syncDirectory(const std::string &dir)
        {
            const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
            if (fd >= 0)
            {
                ::fsync(fd);
                ::close(fd);
            }
        }
    }  // namespace

    void writeFileAtomic(const std::string &path, const std::string &bytes)
    {
        if (path.empty())
            throw Error("cannot write a file with an empty path");
        if (path.back() == '/')
            throw Error("cannot write '" + path + "': the path names a directory");

        // Temporary name in the same directory; hidden (leading dot) so that globs over the final
        // names never pick it up. pid + counter keeps concurrent writers (threads, processes) apart.
        static std::atomic<unsigned long> counter{0};
        const std::size_t slash = path.find_last_of('/');
        const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
        const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
        const std::string tmp = dir + "." + base + ".tmp." + std::to_string(static_cast<long>(::getpid())) + "." +
                                std::to_string(counter.fetch_add(1));

        removeStaleTemporaries(dir, base);
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0)
            fail(path, "cannot create temporary file '" + tmp + "'", errno);

        const char *p = bytes.data();
        std::size_t left = bytes.size();
        while (left > 0)
        {
            const ssize_t n = ::write(fd, p, left);
            if (n < 0)
            {
                if (errno == EINTR)
                    continue;
                const int err = errno;
                ::close(fd);
                ::unlink(tmp.c_str());
                fail(path, "write failed", err);
            }
            p += n;
            left -= static_cast<std::size_t>(n);
        }
        // The data reaches the disk before the name does: after a power loss the final name holds
        // either the old file or the whole new one.
        if (::fsync(fd) != 0)
        {
            const int err = errno;
            ::close(fd);
            ::unlink(tmp.c_str());
            fail(path, "fsync failed", err);
        }
        // close() can report deferred write errors (e.g. on network file systems or a full disk).
        if (::close(fd) != 0)
        {
            const int err = errno;
            ::unlink(tmp.c_str());
            fail(path, "close failed", err);
        }
        if (std::rename(tmp.c_str(), path.c_str()) != 0)
        {
            const int err = errno;
            ::unlink(tmp.c_str());
            fail(path, "rename failed", err);
        }
        syncDirectory(dir);
    }
}  // namespace avin
