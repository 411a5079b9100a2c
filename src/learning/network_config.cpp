// NetworkConfig: defaults from the paper (and, where it is silent, the authors' code), validation
// and a flat string description. No Torch here: this file compiles in a second.
#include "avin/learning/network_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <limits>
#include <locale>
#include <sstream>

#include "avin/grid/error.h"

namespace avin::learning
{
    namespace
    {
        const char *const SOURCE = "network config";

        [[noreturn]] void fail(const std::string &field, const std::string &what)
        {
            throw InputError(SOURCE, field, what);
        }

        void checkRange(const std::string &field, int value, int lo, int hi)
        {
            if (value < lo || value > hi)
                fail(field, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(value));
        }

        std::string upper(std::string text)
        {
            std::transform(text.begin(), text.end(), text.begin(),
                           [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
            return text;
        }

        int parseInt(const std::string &field, const std::string &text)
        {
            // Strict: the whole string must be a decimal integer that fits an int.
            if (text.empty() || text.size() > 12)
                fail(field, "expected an integer, got '" + text + "'");
            std::size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
            if (i == text.size())
                fail(field, "expected an integer, got '" + text + "'");
            long long value = 0;
            for (; i < text.size(); ++i)
            {
                if (!std::isdigit(static_cast<unsigned char>(text[i])))
                    fail(field, "expected an integer, got '" + text + "'");
                value = value * 10 + (text[i] - '0');
            }
            if (text[0] == '-')
                value = -value;
            if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
                fail(field, "integer out of range: '" + text + "'");
            return static_cast<int>(value);
        }

        bool parseBool(const std::string &field, const std::string &text)
        {
            if (text == "true" || text == "1")
                return true;
            if (text == "false" || text == "0")
                return false;
            fail(field, "expected true or false, got '" + text + "'");
        }

        std::vector<int> parseIntList(const std::string &field, const std::string &text)
        {
            std::vector<int> values;
            std::stringstream stream(text);
            std::string item;
            while (std::getline(stream, item, ','))
            {
                values.push_back(parseInt(field, item));
                if (values.size() > static_cast<std::size_t>(NetworkConfig::MAX_LEVELS))
                    fail(field, "more than " + std::to_string(NetworkConfig::MAX_LEVELS) + " entries");
            }
            if (values.empty())
                fail(field, "empty list");
            return values;
        }

        /// Strict decimal floating-point parsing (the whole string, finite, C locale).
        double parseDouble(const std::string &field, const std::string &text)
        {
            if (text.empty() || text.size() > 40)
                fail(field, "expected a number, got '" + text + "'");
            std::istringstream in(text);
            in.imbue(std::locale::classic());
            double value = 0.0;
            in >> value;
            if (!in || in.peek() != std::char_traits<char>::eof() || !std::isfinite(value))
                fail(field, "expected a finite number, got '" + text + "'");
            return value;
        }

        /// The shortest decimal that parses back to exactly @p value.
        std::string formatDouble(double value)
        {
            std::string text;
            for (int precision = 1; precision <= 17; ++precision)
            {
                std::ostringstream out;
                out.imbue(std::locale::classic());
                out << std::setprecision(precision) << value;
                text = out.str();
                std::istringstream in(text);
                in.imbue(std::locale::classic());
                double back = 0.0;
                in >> back;
                if (back == value)
                    break;
            }
            return text;
        }

        std::string joinInts(const std::vector<int> &values)
        {
            std::string text;
            for (std::size_t i = 0; i < values.size(); ++i)
                text += (i ? "," : "") + std::to_string(values[i]);
            return text;
        }

        /// VIN's K for an n x n map in the authors' code: k_values = {8:10, 16:20, 32:40, 64:80,
        /// 128:160}, i.e. 1.25 n (Tamar: 10 / 20 / 36 for 8 / 16 / 28).
        int vinIterations(int side)
        {
            return std::max(1, (5 * side) / 4);
        }

        /// The paper's reward features per level: 1 / 2 / 6, Level-4: 10 (2D); 1 / 5 / 10 (SE(2));
        /// further levels 10.
        std::vector<int> paperLevelFeatures(int levels, bool se2)
        {
            std::vector<int> features = se2 ? std::vector<int>{1, 5, 10} : std::vector<int>{1, 2, 6, 10};
            // Clamp: levels may come from an untrusted file; validate() rejects it later.
            features.resize(static_cast<std::size_t>(std::clamp(levels, 1, NetworkConfig::MAX_LEVELS)), 10);
            return features;
        }
    }  // namespace

    std::string archName(NetworkConfig::Arch arch)
    {
        switch (arch)
        {
            case NetworkConfig::Arch::VIN:
                return "VIN";
            case NetworkConfig::Arch::HVIN:
                return "HVIN";
            case NetworkConfig::Arch::AVIN2D:
                return "AVIN2D";
            case NetworkConfig::Arch::AVINSE2:
                return "AVINSE2";
        }
        fail("arch", "unknown architecture value " + std::to_string(static_cast<int>(arch)));
    }

    NetworkConfig::Arch parseArch(const std::string &name)
    {
        const std::string key = upper(name);
        if (key == "VIN")
            return NetworkConfig::Arch::VIN;
        if (key == "HVIN")
            return NetworkConfig::Arch::HVIN;
        if (key == "AVIN2D" || key == "AVIN-2D" || key == "AVIN")
            return NetworkConfig::Arch::AVIN2D;
        if (key == "AVINSE2" || key == "AVIN-SE2" || key == "AVIN3D" || key == "AVIN-3D")
            return NetworkConfig::Arch::AVINSE2;
        fail("arch", "unknown architecture '" + name + "' (expected VIN, HVIN, AVIN2D or AVINSE2)");
    }

    namespace
    {
        /// The paper's defaults, not validated (fromDescription() may override fields first).
        NetworkConfig paperDefaults(NetworkConfig::Arch arch, int mapSize, int levels)
        {
            using Arch = NetworkConfig::Arch;
            NetworkConfig config;
            config.arch = arch;
            config.mapSize = mapSize;
            if (levels == 0)
                levels = arch == Arch::VIN ? 1 : (mapSize >= 128 ? 4 : 3);
            config.levels = levels;
            config.levelFeatures = paperLevelFeatures(levels, arch == Arch::AVINSE2);
            if (arch == Arch::AVINSE2)
            {
                config.numActions = 10;  // 8 moves + 2 turns
                config.qChannels = 10;
            }
            // Compute K only from sizes that make sense; validate() reports the rest.
            const bool sizesOk = mapSize > 0 && levels > 0 && levels <= NetworkConfig::MAX_LEVELS;
            const int coarseSide = sizesOk ? (mapSize >> (levels - 1)) : 0;
            switch (arch)
            {
                case Arch::VIN:
                    config.K = sizesOk ? vinIterations(mapSize) : 1;
                    config.policyInput = NetworkConfig::PolicyInput::StartQ;
                    break;
                case Arch::HVIN:
                    config.K = sizesOk ? vinIterations(coarseSide) : 1;
                    config.policyInput = NetworkConfig::PolicyInput::StartQ;
                    break;
                case Arch::AVIN2D:
                case Arch::AVINSE2:
                    // 1.5 x VIN's K for an s x s map (authors: int(1.5 * k_values[s])).
                    config.K = sizesOk ? std::max(1, (3 * vinIterations(coarseSide)) / 2) : 1;
                    break;
            }
            return config;
        }
    }  // namespace

    NetworkConfig NetworkConfig::defaults(Arch arch, int mapSize, int levels)
    {
        NetworkConfig config = paperDefaults(arch, mapSize, levels);
        config.validate();
        return config;
    }

    int NetworkConfig::levelSize() const
    {
        if ((arch == Arch::AVIN2D || arch == Arch::AVINSE2) && levels >= 1 && levels <= MAX_LEVELS)
            return mapSize >> (levels - 1);
        return mapSize;
    }

    int NetworkConfig::levelOrientations(int level) const
    {
        if (arch != Arch::AVINSE2 || level < 1 || level > MAX_LEVELS)
            return 1;
        return numOrientations >> (level - 1);
    }

    void NetworkConfig::validate() const
    {
        archName(arch);  // rejects out-of-range enum values
        checkRange("map_size", mapSize, 4, MAX_MAP_SIZE);
        checkRange("k", K, 1, MAX_K);
        checkRange("features", features, 1, MAX_FEATURES);
        checkRange("q_channels", qChannels, 1, 64);
        if (arch == Arch::AVINSE2)
        {
            if (numActions != 10)
                fail("actions", "the SE(2) network has 10 actions (8 moves, 2 turns), got " + std::to_string(numActions));
        }
        else if (numActions != 8)
            fail("actions", "the 2D networks have 8 actions (the eight neighbours), got " + std::to_string(numActions));
        if (mapSize % 2 != 0)
            fail("map_size", "must be even (the robot sits at cell S/2), got " + std::to_string(mapSize));
        switch (arch)
        {
            case Arch::VIN:
                if (levels != 1)
                    fail("levels", "VIN has exactly 1 level, got " + std::to_string(levels));
                break;
            case Arch::HVIN:
            {
                checkRange("levels", levels, 2, MAX_LEVELS);
                const int factor = 1 << (levels - 1);
                if (mapSize % factor != 0 || mapSize / factor < 2)
                    fail("map_size", "HVIN with " + std::to_string(levels) +
                                         " levels needs S to be a multiple of 2^(levels-1) = " + std::to_string(factor) +
                                         " with a coarsest side of at least 2 cells, got " + std::to_string(mapSize));
                checkRange("refine_iterations", refineIterations, 0, MAX_K);
                break;
            }
            case Arch::AVIN2D:
            case Arch::AVINSE2:
            {
                checkRange("levels", levels, 2, MAX_LEVELS);
                // s = S / 2^(levels-1) must be a multiple of 4: level l fills the block
                // [m, s-m) of level l+1 with m = s/4 >= 1, and level l's padding ring reads the
                // coarse cells m-1 and s-m.
                const int factor = 4 << (levels - 1);
                if (mapSize % factor != 0)
                    fail("map_size", archName(arch) + " with " + std::to_string(levels) +
                                         " levels needs S to be a positive multiple of 4 * 2^(levels-1) = " +
                                         std::to_string(factor) + " (each level map has s = S / 2^(levels-1) cells, " +
                                         "a multiple of 4), got " + std::to_string(mapSize));
                if (levelFeatures.size() != static_cast<std::size_t>(levels))
                    fail("level_features", "needs one feature count per level (" + std::to_string(levels) + "), got " +
                                               std::to_string(levelFeatures.size()));
                for (std::size_t l = 0; l < levelFeatures.size(); ++l)
                    checkRange("level_features[" + std::to_string(l) + "]", levelFeatures[l], 1, 256);
                if (arch == Arch::AVINSE2)
                {
                    checkRange("orientations", numOrientations, 4, 256);
                    // Orientation o of level l+1 stands for {2o, 2o+1} of level l.
                    const int factor = 1 << (levels - 1);
                    if (numOrientations % factor != 0 || numOrientations / factor < 2)
                        fail("orientations", "with " + std::to_string(levels) + " levels needs a multiple of 2^(levels-1) = " +
                                                 std::to_string(factor) + " with at least 2 orientations at the top level, got " +
                                                 std::to_string(numOrientations));
                    if (footprint != "centauro")
                        fail("footprint", "unknown footprint '" + footprint + "' (built in: centauro)");
                    if (!std::isfinite(resolution) || !(resolution > 0.0) || resolution > 100.0)
                        fail("resolution", "must be a finite cell size in (0, 100] metres, got " + formatDouble(resolution));
                }
                break;
            }
        }
    }

    std::map<std::string, std::string> NetworkConfig::describe() const
    {
        std::map<std::string, std::string> d;
        d["arch"] = archName(arch);
        d["map_size"] = std::to_string(mapSize);
        d["k"] = std::to_string(K);
        d["levels"] = std::to_string(levels);
        d["features"] = std::to_string(features);
        d["q_channels"] = std::to_string(qChannels);
        d["actions"] = std::to_string(numActions);
        if (arch == Arch::HVIN)
            d["refine_iterations"] = std::to_string(refineIterations);
        if (arch == Arch::VIN || arch == Arch::HVIN)
            d["policy_input"] = policyInput == PolicyInput::StartQ ? "start_q" : "neighbour_values";
        if (arch == Arch::AVIN2D || arch == Arch::AVINSE2)
        {
            d["level_features"] = joinInts(levelFeatures);
            d["shared_transition"] = sharedTransition ? "true" : "false";
        }
        if (arch == Arch::AVINSE2)
        {
            d["orientations"] = std::to_string(numOrientations);
            d["footprint"] = footprint;
            d["resolution"] = formatDouble(resolution);
            // Written only when on: descriptions (model files, cards, checkpoint fingerprints) from
            // before the key existed read as off, and still match one written now without context.
            if (footprintContext)
                d["footprint_context"] = "true";
        }
        return d;
    }

    NetworkConfig NetworkConfig::fromDescription(const std::map<std::string, std::string> &description)
    {
        auto find = [&](const std::string &key) -> const std::string * {
            auto it = description.find(key);
            return it == description.end() ? nullptr : &it->second;
        };
        const std::string *archText = find("arch");
        const std::string *sizeText = find("map_size");
        if (!archText)
            fail("arch", "missing");
        if (!sizeText)
            fail("map_size", "missing");
        const Arch arch = parseArch(*archText);
        const int mapSize = parseInt("map_size", *sizeText);
        const int levels = find("levels") ? parseInt("levels", *find("levels")) : 0;

        // Start from the defaults without validating them: the description may fix what the
        // defaults alone would reject (e.g. level_features for a non-default level count).
        NetworkConfig config = paperDefaults(arch, mapSize, levels);
        const bool avin = arch == Arch::AVIN2D || arch == Arch::AVINSE2;
        if (!avin)
            config.policyInput = PolicyInput::NeighbourValues;  // descriptions from before policy_input
        if (arch == Arch::AVINSE2)
            config.footprintContext = false;  // descriptions from before footprint_context
        for (const auto &[key, value] : description)
        {
            if (key == "arch" || key == "map_size" || key == "levels")
                continue;
            if (key == "k")
                config.K = parseInt(key, value);
            else if (key == "features")
                config.features = parseInt(key, value);
            else if (key == "q_channels")
                config.qChannels = parseInt(key, value);
            else if (key == "actions")
                config.numActions = parseInt(key, value);
            else if (key == "refine_iterations" && arch == Arch::HVIN)
                config.refineIterations = parseInt(key, value);
            else if (key == "level_features" && avin)
                config.levelFeatures = parseIntList(key, value);
            else if (key == "shared_transition" && avin)
                config.sharedTransition = parseBool(key, value);
            else if (key == "policy_input" && !avin)
            {
                if (value == "start_q")
                    config.policyInput = PolicyInput::StartQ;
                else if (value == "neighbour_values")
                    config.policyInput = PolicyInput::NeighbourValues;
                else
                    fail(key, "'" + value + "' is not start_q or neighbour_values");
            }
            else if (key == "orientations" && arch == Arch::AVINSE2)
                config.numOrientations = parseInt(key, value);
            else if (key == "footprint" && arch == Arch::AVINSE2)
                config.footprint = value;
            else if (key == "resolution" && arch == Arch::AVINSE2)
                config.resolution = parseDouble(key, value);
            else if (key == "footprint_context" && arch == Arch::AVINSE2)
                config.footprintContext = parseBool(key, value);
            else
                fail(key, "unknown key for " + archName(arch));
        }
        config.validate();
        return config;
    }

    bool NetworkConfig::operator==(const NetworkConfig &other) const
    {
        return describe() == other.describe();
    }
}  // namespace avin::learning
