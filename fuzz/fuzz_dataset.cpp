// libFuzzer target: the .avds expert dataset reader, avin::data::loadDataset.
//
// The format ends in an FNV-1a 64 checksum of everything before it, which a mutated input would
// almost never match, so the fuzzer would only ever exercise the checksum test. This target
// therefore writes the input with its last 8 bytes replaced by the correct checksum (inputs of
// at least 16 bytes), so that the mutations reach the field-by-field validation behind it. A
// reproducer is the input as libFuzzer saved it; run it through this target (or fix the
// checksum the same way) to get the file loadDataset failed on. AVIN_FUZZ_RAW=1 turns the
// fix-up off.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    std::string bytes(reinterpret_cast<const char *>(data), size);
    if (!avin_fuzz::rawMode() && bytes.size() >= 16)
    {
        const std::uint64_t h = avin::data::datasetChecksum(bytes.data(), bytes.size() - 8);
        std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);  // little-endian, as the format
    }
    const std::string path = avin_fuzz::writeFile("data.avds", bytes);
    try
    {
        const avin::data::Dataset ds = avin::data::loadDataset(path);
        volatile std::size_t n = ds.numTasks() + ds.environments.size();
        (void)n;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
