#pragma once
// Shared helpers for the libFuzzer targets in this folder.
//
// Contract of every target: the parser under test may reject an input only with avin::InputError
// (or avin::QueryError where the API documents it). Anything else -- another exception escaping,
// a crash, a sanitizer report, a timeout, an out-of-memory -- is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <unistd.h>

namespace avin_fuzz
{
    /** A private directory for this process (the loaders read files, not memory buffers),
     *  created once and removed at exit: under $TMPDIR if set, else /dev/shm (a RAM file system:
     *  rewriting a file in place on ext4 waits for the disk on every input, 10x slower), else /tmp. */
    inline const std::string &workDir()
    {
        static const std::string dir = [] {
            const char *tmp = std::getenv("TMPDIR");
            std::string base = tmp && *tmp ? tmp : (access("/dev/shm", W_OK | X_OK) == 0 ? "/dev/shm" : "/tmp");
            std::string templ = base + "/avin-fuzz-XXXXXX";
            if (!mkdtemp(templ.data()))
            {
                std::perror("avin fuzz: mkdtemp");
                std::abort();
            }
            static std::string keep;
            keep = templ;
            std::atexit([] {
                // Best effort: the files we wrote, then the directory (ignore anything else).
                for (const char *name : {"input", "map.yaml", "map.pgm", "map.png", "map16.pgm", "image",
                                         "footprint.yaml", "data.avds", "grid.map", "tasks.scen"})
                    std::remove((keep + "/" + name).c_str());
                rmdir(keep.c_str());
            });
            return templ;
        }();
        return dir;
    }

    /** Writes @p data to <workDir>/@p name (truncating) and returns the path. The same path is
     *  reused for every input of the process. */
    inline std::string writeInput(const std::string &name, const std::uint8_t *data, std::size_t size)
    {
        const std::string path = workDir() + "/" + name;
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
        out.close();
        if (!out)
        {
            std::fprintf(stderr, "avin fuzz: cannot write %s\n", path.c_str());
            std::abort();
        }
        return path;
    }

    inline std::string writeFile(const std::string &name, const std::string &bytes)
    {
        return writeInput(name, reinterpret_cast<const std::uint8_t *>(bytes.data()), bytes.size());
    }

    /** True when AVIN_FUZZ_RAW=1: targets that fix up a checksum or CRC before parsing (so that
     *  mutations reach the parser) leave the input as it is. */
    inline bool rawMode()
    {
        static const bool raw = [] {
            const char *v = std::getenv("AVIN_FUZZ_RAW");
            return v && std::string(v) == "1";
        }();
        return raw;
    }
}  // namespace avin_fuzz
