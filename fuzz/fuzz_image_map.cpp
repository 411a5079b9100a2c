// libFuzzer target: the bare image loader, avin::grid::loadImageMap (PGM P5/P2 and PNG, chosen by
// the magic bytes). Built twice, as fuzz_pgm and fuzz_png: the same entry point, with a corpus
// and a dictionary for each format.
//
// Regression inputs of earlier findings (empty IDAT, chunk lengths beyond the file, raw sizes
// above 2^31) are in fuzz/findings/; scripts/fuzz.sh replays them.
#include <cstddef>
#include <cstdint>
#include <string>

#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string path = avin_fuzz::writeInput("image", data, size);
    try
    {
        const avin::grid::OccupancyGrid grid = avin::grid::loadImageMap(path, 0.05, -1.5, 2.0);
        volatile int n = grid.width() + grid.height();
        (void)n;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
