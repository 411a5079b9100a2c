#include "avin/grid/input_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "avin/grid/error.h"

namespace avin
{
    namespace
    {
        /** An open, checked descriptor; closed on scope exit. */
        class CheckedFile
        {
        public:
            CheckedFile(const std::string &path, const std::string &what, std::uintmax_t maxBytes)
            {
                if (path.empty())
                    throw InputError("(empty path)", "", what + ": no file name given");
                // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
                fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
                if (fd_ < 0)
                {
                    const int err = errno;
                    throw InputError(path, "", "cannot open the " + what + ": " +
                                                   (err == ENOENT ? std::string("file not found")
                                                                  : std::error_code(err, std::generic_category()).message()));
                }
                struct stat st{};
                if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode))
                {
                    ::close(fd_);
                    throw InputError(path, "", "not a regular file (a directory, FIFO or device cannot be a " + what +
                                                   ")");
                }
                size_ = static_cast<std::uintmax_t>(st.st_size);
                if (size_ > maxBytes)
                {
                    ::close(fd_);
                    throw InputError(path, "", "file is " + std::to_string(size_) + " bytes, more than the limit of " +
                                                   std::to_string(maxBytes) + " bytes for a " + what);
                }
            }
            ~CheckedFile()
            {
                ::close(fd_);
            }
            CheckedFile(const CheckedFile &) = delete;
            CheckedFile &operator=(const CheckedFile &) = delete;

            std::uintmax_t size() const
            {
                return size_;
            }

            /** At most size() bytes: the file may shrink while it is read, never grow the result. */
            std::string readAll(const std::string &path, const std::string &what) const
            {
                std::string bytes(static_cast<std::size_t>(size_), '\0');
                std::size_t got = 0;
                while (got < bytes.size())
                {
                    const ssize_t n = ::read(fd_, bytes.data() + got, bytes.size() - got);
                    if (n < 0 && errno == EINTR)
                        continue;
                    if (n < 0)
                        throw InputError(path, "", "cannot read the " + what + ": " +
                                                       std::error_code(errno, std::generic_category()).message());
                    if (n == 0)
                        break;
                    got += static_cast<std::size_t>(n);
                }
                bytes.resize(got);
                return bytes;
            }

        private:
            int fd_{-1};
            std::uintmax_t size_{0};
        };
    }  // namespace

    std::string printableText(const std::string &s, std::size_t maxChars)
    {
        std::string out;
        for (std::size_t i = 0; i < s.size() && out.size() < maxChars; ++i)
        {
            const auto c = static_cast<unsigned char>(s[i]);
            out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
        }
        return out;
    }

    std::string quotedName(const std::string &name)
    {
        const bool plain = !name.empty() && name.size() <= 40 &&
                           std::all_of(name.begin(), name.end(), [](char c) {
                               return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
                           });
        return plain ? "'" + name + "'" : std::string("(a key that is not a plain name)");
    }

    std::uintmax_t requireRegularFile(const std::string &path, const std::string &what, std::uintmax_t maxBytes)
    {
        return CheckedFile(path, what, maxBytes).size();
    }

    std::string readInputFile(const std::string &path, const std::string &what, std::uintmax_t maxBytes)
    {
        return CheckedFile(path, what, maxBytes).readAll(path, what);
    }
}  // namespace avin
