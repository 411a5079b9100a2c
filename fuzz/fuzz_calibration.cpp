// libFuzzer target: the value calibration reader, avin::learning::ValueCalibration::parse (JSON
// curves per level), and the lookup of an accepted calibration.
#include <cstddef>
#include <cstdint>
#include <string>

#include "avin/grid/error.h"
#include "avin/learning/value_map.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char *>(data), size);
    try
    {
        const auto cal = avin::learning::ValueCalibration::parse(text, "fuzz.calib.json");
        volatile double v = 0;
        for (int l = 0; l < cal.levels(); ++l)
            v = v + cal.apply(l, -1e9) + cal.apply(l, 0.5) + cal.apply(l, 1e9);
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
