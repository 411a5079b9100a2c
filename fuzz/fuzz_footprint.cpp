// libFuzzer target: the footprint YAML reader, avin::grid::Footprint::loadYaml (and the reach of
// an accepted footprint).
#include <cstddef>
#include <cstdint>
#include <string>

#include "avin/grid/error.h"
#include "avin/grid/footprint.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string path = avin_fuzz::writeInput("footprint.yaml", data, size);
    try
    {
        const avin::grid::Footprint fp = avin::grid::Footprint::loadYaml(path);
        volatile double r = fp.reach() + fp.wheelRadius();
        (void)r;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
