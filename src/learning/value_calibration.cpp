// ValueCalibration's file format and lookup, without the network: Torch-free and Model-free, so
// the parser can be fuzzed on its own (fuzz/fuzz_calibration.cpp). Fitting a calibration to a model
// (fit, evaluate, checkModel) is in value_map.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/input_file.h"
#include "avin/learning/value_map.h"

namespace avin::learning
{
    namespace
    {
        constexpr const char *FORMAT = "avin-value-calibration-1";
        constexpr std::uintmax_t MAX_CALIBRATION_BYTES = std::uintmax_t(16) << 20;

        double interpolate(const ValueCalibration::Curve &c, double v)
        {
            if (v <= c.value.front())
                return c.cost.front();
            if (v >= c.value.back())
                return c.cost.back();
            const auto it = std::upper_bound(c.value.begin(), c.value.end(), v);
            const std::size_t i = static_cast<std::size_t>(it - c.value.begin());
            const double t = (v - c.value[i - 1]) / (c.value[i] - c.value[i - 1]);
            return c.cost[i - 1] + t * (c.cost[i] - c.cost[i - 1]);
        }

        void validateCurve(const ValueCalibration::Curve &c, const std::string &source, const std::string &where)
        {
            if (c.value.empty() || c.value.size() != c.cost.size())
                throw InputError(source, where, "value and cost need the same, non-zero number of knots");
            for (std::size_t i = 0; i < c.value.size(); ++i)
            {
                if (!std::isfinite(c.value[i]) || !std::isfinite(c.cost[i]) || c.cost[i] < 0)
                    throw InputError(source, where, "knot " + std::to_string(i) + " is not finite or has a negative cost");
                if (i > 0 && !(c.value[i] > c.value[i - 1]))
                    throw InputError(source, where, "values must be strictly increasing (knot " + std::to_string(i) + ")");
            }
            // monotone in one direction: never increasing or never decreasing
            bool up = false, down = false;
            for (std::size_t i = 1; i < c.cost.size(); ++i)
            {
                up = up || c.cost[i] > c.cost[i - 1] + 1e-9;
                down = down || c.cost[i] < c.cost[i - 1] - 1e-9;
            }
            if (up && down)
                throw InputError(source, where, "costs must be monotone in the value (they both rise and fall)");
        }
    }  // namespace

    double ValueCalibration::apply(int level, double v) const
    {
        return interpolate(curves_.at(static_cast<std::size_t>(level)), v);
    }

    std::string ValueCalibration::fileDigest(const std::string &path)
    {
        requireRegularFile(path, "file to digest", std::numeric_limits<std::uintmax_t>::max());
        std::ifstream in(path, std::ios::binary);
        if (!in)
            throw InputError(path, "", "cannot open the file to digest it");
        std::uint64_t h = 1469598103934665603ULL;
        char buf[1 << 16];
        while (in.read(buf, sizeof buf) || in.gcount() > 0)
        {
            for (std::streamsize i = 0; i < in.gcount(); ++i)
            {
                h ^= static_cast<unsigned char>(buf[i]);
                h *= 1099511628211ULL;
            }
            if (!in)
                break;
        }
        char hex[17];
        std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
        return hex;
    }

    void ValueCalibration::checkModelFile(const std::string &modelPath, const std::string &source) const
    {
        if (modelDigest_.empty())
            return;
        const std::string d = fileDigest(modelPath);
        if (d != modelDigest_)
            throw InputError(source, "model_digest", "the calibration was fitted for a model file with digest " +
                                                         modelDigest_ + ", but " + modelPath + " has digest " + d +
                                                         " (refit it: avin calibrate)");
    }

    void ValueCalibration::save(const std::string &path) const
    {
        nlohmann::json j;
        j["format"] = FORMAT;
        j["architecture"] = architecture_;
        j["model_digest"] = modelDigest_;
        for (const auto &c : curves_)
            j["levels"].push_back({{"value", c.value}, {"cost", c.cost}});
        j["fit"] = {{"samples", fitStats_.samples},
                    {"rmse_cells", fitStats_.rmse},
                    {"mean_abs_relative_error", fitStats_.meanAbsRelError},
                    {"mean_bias_cells", fitStats_.meanBias}};
        writeFileAtomic(path, j.dump(1) + "\n");
    }

    ValueCalibration ValueCalibration::load(const std::string &path)
    {
        return parse(readInputFile(path, "value calibration file", MAX_CALIBRATION_BYTES), path);
    }

    ValueCalibration ValueCalibration::parse(const std::string &text, const std::string &source)
    {
        const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
        if (j.is_discarded() || !j.is_object())
            throw InputError(source, "", "not a JSON object");
        if (!j.contains("format") || !j["format"].is_string() || j["format"].get<std::string>() != FORMAT)
            throw InputError(source, "format", std::string("expected \"") + FORMAT + "\"");
        if (!j.contains("architecture") || !j["architecture"].is_string())
            throw InputError(source, "architecture", "missing or not a string");
        if (!j.contains("levels") || !j["levels"].is_array() || j["levels"].empty() ||
            j["levels"].size() > NetworkConfig::MAX_LEVELS)
            throw InputError(source, "levels", "expected an array of 1.." + std::to_string(NetworkConfig::MAX_LEVELS) +
                                                   " curves");
        ValueCalibration cal;
        cal.architecture_ = j["architecture"].get<std::string>();
        if (j.contains("model_digest"))
        {
            if (!j["model_digest"].is_string())
                throw InputError(source, "model_digest", "not a string");
            cal.modelDigest_ = j["model_digest"].get<std::string>();
        }
        for (std::size_t l = 0; l < j["levels"].size(); ++l)
        {
            const auto &lv = j["levels"][l];
            const std::string where = "levels[" + std::to_string(l) + "]";
            if (!lv.is_object() || !lv.contains("value") || !lv.contains("cost") || !lv["value"].is_array() ||
                !lv["cost"].is_array() || lv["value"].size() > 100000)
                throw InputError(source, where, "expected {\"value\": [...], \"cost\": [...]}");
            Curve c;
            for (const auto &v : lv["value"])
            {
                if (!v.is_number())
                    throw InputError(source, where + ".value", "not a number");
                c.value.push_back(v.get<double>());
            }
            for (const auto &v : lv["cost"])
            {
                if (!v.is_number())
                    throw InputError(source, where + ".cost", "not a number");
                c.cost.push_back(v.get<double>());
            }
            validateCurve(c, source, where);
            cal.curves_.push_back(std::move(c));
        }
        if (j.contains("fit") && j["fit"].is_object())
        {
            const auto &f = j["fit"];
            auto num = [&](const char *k) { return f.contains(k) && f[k].is_number() ? f[k].get<double>() : 0.0; };
            // Clamped before the conversion: 1e300 is a valid JSON number but no size_t.
            cal.fitStats_.samples = static_cast<std::size_t>(std::clamp(num("samples"), 0.0, 1e15));
            cal.fitStats_.rmse = num("rmse_cells");
            cal.fitStats_.meanAbsRelError = num("mean_abs_relative_error");
            cal.fitStats_.meanBias = num("mean_bias_cells");
        }
        return cal;
    }
}  // namespace avin::learning
