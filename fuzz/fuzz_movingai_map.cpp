// libFuzzer target: the MovingAI .map reader, avin::grid::loadMovingAIMap.
#include <cstddef>
#include <cstdint>
#include <string>

#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string path = avin_fuzz::writeInput("grid.map", data, size);
    try
    {
        const avin::grid::OccupancyGrid grid = avin::grid::loadMovingAIMap(path);
        volatile int n = grid.width() + grid.height();
        (void)n;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
