// libFuzzer target: the model card reader the planners and tools use,
// avin::learning::cardCornerCutting (<model>.json: size bound, nesting bound, the move rule entry).
#include <cstddef>
#include <cstdint>
#include <string>

#include "avin/grid/error.h"
#include "avin/learning/model.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string card = avin_fuzz::writeInput("m.pt.json", data, size);
    try
    {
        volatile bool rule = avin::learning::cardCornerCutting(card.substr(0, card.size() - 5)).value_or(false);
        (void)rule;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
