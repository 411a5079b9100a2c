// libFuzzer target: the ompl_benchmark .cfg reader, avin::planning::parseBenchmarkConfig.
// src/ompl/benchmark_config.cpp needs no OMPL header and is compiled straight into this target.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "avin/grid/error.h"
#include "avin/ompl/benchmark_config.h"

namespace
{
    // The planner registry's keys (src/ompl/planner_registry.cpp), so [planner] sections parse.
    const std::vector<std::string> &knownPlanners()
    {
        static const std::vector<std::string> keys = {
            "rrtconnect", "rrt",         "lazyrrt",   "rrtstar",   "informedrrtstar",       "sorrtstar",
            "rrtsharp",   "rrtxstatic",  "trrt",      "bitrrt",    "lbtrrt",                "lazylbtrrt",
            "bitstar",    "abitstar",    "aitstar",   "fmt",       "bfmt",                  "prm",
            "prmstar",    "lazyprm",     "lazyprmstar", "spars",   "spars2",                "kpiece",
            "bkpiece",    "lbkpiece",    "est",       "biest",     "projest",               "sbl",
            "stride",     "pdst",        "sst",       "rlrt",      "birlrt",                "anytimepathshortening",
            "cforest",    "latticeastar", "grid2dastar", "avinguided", "avinrollout",       "grid2davinrollout"};
        return keys;
    }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char *>(data), size);
    try
    {
        const avin::planning::BenchmarkConfig cfg =
            avin::planning::parseBenchmarkConfig(text, "fuzz.cfg", "/nonexistent/base", knownPlanners());
        // Touch the result so that nothing is optimised away.
        volatile std::size_t n = cfg.problems.size() + cfg.planners.size() + cfg.benchmark.output.size();
        (void)n;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
