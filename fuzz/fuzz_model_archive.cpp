// libFuzzer target: the Torch-free LibTorch archive check, avin::learning::checkTorchArchiveBytes
// (src/learning/archive_check.cpp, compiled into this target; no LibTorch involved).
//
// Every zip entry carries a CRC-32, which a mutated entry would almost never match, so the fuzzer
// would only ever exercise the CRC test. This target therefore recomputes, before the check, the
// CRC of every stored entry it can locate (central directory, local header, data descriptor), so
// that mutations reach the pickle scanner, the tensor-record checks and the text checks behind it.
// Deflated entries keep their CRC: their mutations exercise the inflater. A reproducer is the input
// as libFuzzer saved it; run it through this target to get the bytes the check failed on.
// AVIN_FUZZ_RAW=1 turns the fix-up off.
//
// Contract: the check may reject an input only with avin::InputError; any other exception, a crash,
// a sanitizer report, a timeout or running out of memory is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "avin/grid/error.h"
#include "avin/learning/archive_check.h"
#include "fuzz_common.h"

namespace
{
    std::uint64_t le(const std::string &b, std::size_t at, int n)
    {
        std::uint64_t v = 0;
        for (int i = n - 1; i >= 0; --i)
            v = (v << 8) | static_cast<unsigned char>(b[at + std::size_t(i)]);
        return v;
    }
    void put32(std::string &b, std::size_t at, std::uint32_t v)
    {
        if (at <= b.size() && b.size() - at >= 4)
            for (int i = 0; i < 4; ++i)
                b[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
    }
    bool fits(const std::string &b, std::uint64_t at, std::uint64_t len)
    {
        return at <= b.size() && len <= b.size() - at;
    }

    /** Gives every stored entry found through the (classic) central directory its correct CRC. */
    void fixCrcs(std::string &b)
    {
        if (b.size() < 22)
            return;
        std::size_t end = b.rfind(std::string("PK\x05\x06", 4));
        if (end == std::string::npos || !fits(b, end, 22))
            return;
        std::uint64_t pos = le(b, end + 16, 4);
        for (std::uint64_t i = 0, n = le(b, end + 10, 2); i < n && fits(b, pos, 46) && le(b, pos, 4) == 0x02014b50; ++i)
        {
            const std::uint64_t flags = le(b, pos + 8, 2), method = le(b, pos + 10, 2), comp = le(b, pos + 20, 4);
            const std::uint64_t local = le(b, pos + 42, 4);
            if (method == 0 && fits(b, local, 30) && le(b, local, 4) == 0x04034b50)
            {
                const std::uint64_t data = local + 30 + le(b, local + 26, 2) + le(b, local + 28, 2);
                if (fits(b, data, comp))
                {
                    const std::uint32_t crc = avin::learning::crc32(std::string_view(b).substr(data, comp));
                    put32(b, pos + 16, crc);
                    if (!(flags & 8) || le(b, local + 14, 4) != 0)
                        put32(b, local + 14, crc);
                    if (flags & 8)
                        put32(b, data + comp + (fits(b, data + comp, 4) && le(b, data + comp, 4) == 0x08074b50 ? 4 : 0), crc);
                }
            }
            pos += 46 + le(b, pos + 28, 2) + le(b, pos + 30, 2) + le(b, pos + 32, 2);
        }
    }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    std::string bytes(reinterpret_cast<const char *>(data), size);
    if (!avin_fuzz::rawMode())
        fixCrcs(bytes);
    try
    {
        avin::learning::checkTorchArchiveBytes("fuzz-input", bytes, "model");
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
