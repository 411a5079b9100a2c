// libFuzzer target: the MovingAI .scen reader, avin::grid::loadMovingAIScen, and the cell
// conversions a caller applies to what it returns.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string path = avin_fuzz::writeInput("tasks.scen", data, size);
    try
    {
        const std::vector<avin::grid::ScenarioEntry> entries = avin::grid::loadMovingAIScen(path);
        volatile int sum = 0;
        for (const auto &e : entries)
        {
            // Validated entries must convert to cells inside the map.
            int sx, sy, gx, gy;
            e.startCell(sx, sy);
            e.goalCell(gx, gy);
            if (sx < 0 || sy < 0 || sx >= e.mapWidth || sy >= e.mapHeight || gx < 0 || gy < 0 ||
                gx >= e.mapWidth || gy >= e.mapHeight)
                __builtin_trap();
            sum = sum + sx + gy;
        }
        (void)sum;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
