#pragma once
// Reading user input files: one place that refuses what is not a regular file (directories, FIFOs
// that would block forever, devices such as /dev/zero that never end) and bounds what is read by
// the format's own limit, so every reader fails with a clear avin::InputError instead of hanging
// or exhausting memory.
#include <cstdint>
#include <string>

namespace avin
{
    /** Throws avin::InputError naming @p path unless it is an existing regular file of at most
     *  @p maxBytes bytes; @p what names the kind of file in the message ("dataset", "model file").
     *  Returns the file's size. The check opens the file without blocking (O_NONBLOCK), so a FIFO
     *  is refused, not waited on. */
    std::uintmax_t requireRegularFile(const std::string &path, const std::string &what, std::uintmax_t maxBytes);

    /** @p name in quotes when it looks like a field name (letters, digits, '_', '-', '.', at most 40
     *  characters), else "(a key that is not a plain name)": messages about unknown keys must not
     *  echo the bytes of a file that was never in this format (a secret passed by mistake). */
    std::string quotedName(const std::string &name);

    /** @p s with every byte outside printable ASCII as '?', cut at @p maxChars: for third-party
     *  messages (yaml-cpp, stb, LibTorch) that may quote the input. */
    std::string printableText(const std::string &s, std::size_t maxChars = 200);

    /** The whole file, after the checks of requireRegularFile (done on the same open descriptor). */
    std::string readInputFile(const std::string &path, const std::string &what, std::uintmax_t maxBytes);
}  // namespace avin
