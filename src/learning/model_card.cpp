// Model cards (<model>.json) as the library reads them, without the network: Torch-free, so the
// reader can be fuzzed on its own (fuzz/fuzz_model_card.cpp).
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "avin/grid/error.h"
#include "avin/grid/input_file.h"
#include "avin/learning/model.h"

namespace avin::learning
{
    namespace
    {
        constexpr std::uintmax_t MAX_CARD_BYTES = std::uintmax_t(16) << 20;
        constexpr int MAX_CARD_NESTING = 64;
    }  // namespace

    std::string readModelCardText(const std::string &cardPath)
    {
        std::string text = readInputFile(cardPath, "model card", MAX_CARD_BYTES);
        // Cards are rewritten with json::dump, which recurses once per level: a card nested 100,000
        // deep would overflow the stack there. Ours are 3 deep.
        int depth = 0;
        bool inString = false;
        for (std::size_t i = 0; i < text.size(); ++i)
        {
            const char c = text[i];
            if (inString)
            {
                if (c == '\\')
                    ++i;  // the escaped character cannot end the string
                else if (c == '"')
                    inString = false;
            }
            else if (c == '"')
                inString = true;
            else if ((c == '{' || c == '[') && ++depth > MAX_CARD_NESTING)
                throw InputError(cardPath, "", "model card nested more than " + std::to_string(MAX_CARD_NESTING) + " levels deep");
            else if (c == '}' || c == ']')
                --depth;
        }
        return text;
    }

    std::optional<bool> cardCornerCutting(const std::string &modelPath)
    {
        const std::string cardPath = modelPath + ".json";
        std::error_code noCard;
        if (!std::filesystem::exists(std::filesystem::symlink_status(cardPath, noCard)))
            return std::nullopt;
        const nlohmann::json card = nlohmann::json::parse(readModelCardText(cardPath), nullptr, /*allow_exceptions=*/false);
        if (card.is_discarded() || !card.is_object())
            throw InputError(cardPath, "", "model card is not a JSON object");
        const auto dataset = card.find("dataset");
        if (dataset == card.end() || !dataset->is_object() || !dataset->contains("corner_cutting"))
            return std::nullopt;
        const nlohmann::json &rule = dataset->at("corner_cutting");
        if (!rule.is_boolean())
            throw InputError(cardPath, "dataset.corner_cutting", "expected true or false, found " +
                                 // dump() recurses per level: only scalars are printed, as text.
                                 (rule.is_primitive() ? printableText(rule.dump(), 80) : std::string(rule.type_name())));
        return rule.get<bool>();
    }
}  // namespace avin::learning
