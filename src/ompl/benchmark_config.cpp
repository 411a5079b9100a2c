#include "avin/ompl/benchmark_config.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "avin/grid/error.h"
#include "avin/grid/input_file.h"

namespace avin::planning
{
    namespace
    {
        constexpr std::size_t MAX_CFG_BYTES = 4 << 20;

        std::string trim(const std::string &s)
        {
            const auto b = s.find_first_not_of(" \t\r");
            if (b == std::string::npos)
                return "";
            const auto e = s.find_last_not_of(" \t\r");
            return s.substr(b, e - b + 1);
        }
        std::string lower(std::string s)
        {
            std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            return s;
        }
        std::string joinKnown(const std::vector<std::string> &v)
        {
            std::string s;
            for (const auto &k : v)
                s += (s.empty() ? "" : ", ") + k;
            return s;
        }

        class Parser
        {
        public:
            Parser(std::string source, std::string baseDir, const std::vector<std::string> &known)
              : source_(std::move(source)), baseDir_(std::move(baseDir)), known_(known.begin(), known.end()), knownList_(known)
            {
            }

            [[noreturn]] void fail(int line, const std::string &what) const
            {
                throw InputError(source_, line > 0 ? "line " + std::to_string(line) : "", what);
            }

            double number(const CfgValue &v, const std::string &key) const
            {
                const std::string s = trim(v.value);
                if (s.empty())
                    fail(v.line, key + ": a number is required");
                errno = 0;
                char *end = nullptr;
                const double d = std::strtod(s.c_str(), &end);
                if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(d))
                    fail(v.line, key + ": '" + s + "' is not a finite number");
                return d;
            }
            long long integer(const CfgValue &v, const std::string &key, long long lo, long long hi) const
            {
                const std::string s = trim(v.value);
                errno = 0;
                char *end = nullptr;
                const long long n = std::strtoll(s.c_str(), &end, 10);
                if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
                    fail(v.line, key + ": '" + s + "' is not an integer");
                if (n < lo || n > hi)
                    fail(v.line, key + ": " + s + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
                return n;
            }
            std::string resolve(const std::string &p) const
            {
                if (p.empty())
                    return p;
                const std::filesystem::path path(p);
                return path.is_absolute() ? p : (std::filesystem::path(baseDir_) / path).lexically_normal().string();
            }

            BenchmarkConfig parse(const std::string &text)
            {
                if (text.size() > MAX_CFG_BYTES)
                    fail(0, "file larger than 4 MiB: not a benchmark config");
                std::istringstream in(text);
                std::string raw;
                int lineNo = 0;
                std::string section;
                bool sawBenchmark = false;
                while (std::getline(in, raw))
                {
                    ++lineNo;
                    if (raw.find('\0') != std::string::npos)
                        fail(lineNo, "binary data (NUL byte): not a text config");
                    const auto hash = raw.find('#');
                    const std::string line = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
                    if (line.empty())
                        continue;
                    if (line.front() == '[')
                    {
                        if (line.back() != ']')
                            fail(lineNo, "malformed section header '" + line + "'");
                        section = lower(trim(line.substr(1, line.size() - 2)));
                        finishProblem();
                        if (section == "problem")
                        {
                            problem_ = ProblemConfig{};
                            problem_->line = lineNo;
                            seen_.clear();
                        }
                        else if (section == "benchmark")
                        {
                            if (sawBenchmark)
                                fail(lineNo, "a second [benchmark] section");
                            sawBenchmark = true;
                        }
                        else if (section != "planner")
                            fail(lineNo, "unknown section [" + section + "] (known: [problem], [benchmark], [planner])");
                        continue;
                    }
                    const auto eq = line.find('=');
                    if (eq == std::string::npos)
                        fail(lineNo, "expected 'key = value', got '" + line + "'");
                    const std::string key = trim(line.substr(0, eq));
                    const CfgValue value{trim(line.substr(eq + 1)), lineNo};
                    if (key.empty())
                        fail(lineNo, "empty key");
                    if (section.empty())
                        fail(lineNo, "'" + key + "' before any section");
                    if (section == "problem")
                        problemKey(key, value);
                    else if (section == "benchmark")
                        benchmarkKey(key, value);
                    else
                        plannerKey(lower(key), value);
                }
                finishProblem();
                if (!sawBenchmark)
                    fail(0, "missing [benchmark] section (time_limit, mem_limit, run_count are required)");
                for (const char *k : {"time_limit", "mem_limit", "run_count"})
                    if (!benchSeen_.count(k))
                        fail(0, std::string("[benchmark] ") + k + " is required");
                if (cfg_.problems.empty())
                    fail(0, "no [problem] section");
                if (cfg_.planners.empty())
                    fail(0, "no planner in [planner] (known: " + joinKnown(knownList_) + ")");
                return std::move(cfg_);
            }

            BenchmarkConfig cfg_;

        private:
            void once(const std::string &key, int line)
            {
                if (!seen_.insert(key).second)
                    fail(line, "'" + key + "' given twice in this section");
            }

            void problemKey(const std::string &key, const CfgValue &v)
            {
                ProblemConfig &p = *problem_;
                auto pose = [&](std::optional<PoseSpec> &target, const std::string &axis) {
                    if (!target)
                        target = PoseSpec{};
                    const double d = number(v, key);
                    if (axis == "x")
                        target->x = d;
                    else if (axis == "y")
                        target->y = d;
                    else
                    {
                        target->theta = d;
                        target->hasTheta = true;
                    }
                };
                static const std::set<std::string> declared = {
                    "name", "world", "robot", "model", "objective", "objective.threshold", "threshold", "statespace",
                    "solution_length", "resolution", "corner_cutting", "turningradius", "control", "start.x",
                    "start.y", "start.theta", "goal.x", "goal.y", "goal.theta", "volume.min.x", "volume.min.y",
                    "volume.max.x", "volume.max.y", "generate.kind", "generate.size", "generate.count", "generate.seed", "generate.min_expansions"};
                if (!declared.count(key))
                {
                    if (key.rfind("start.", 0) == 0 || key.rfind("goal.", 0) == 0 || key.rfind("volume.", 0) == 0)
                        fail(v.line, "'" + key + "': only 2D/SE(2) problems (x, y, theta) are supported");
                    if (key.rfind("generate.", 0) == 0)
                        fail(v.line, "unknown key '" + key + "' (known: generate.kind, generate.size, generate.count, generate.seed, generate.min_expansions)");
                    // OMPL.app: undeclared problem keys are SpaceInformation parameters for all planners;
                    // the runner rejects the ones no SpaceInformation declares.
                    p.context.emplace_back(lower(key), v);
                    return;
                }
                once(key, v.line);
                if (key == "name")
                    p.name = v.value;
                else if (key == "world")
                    p.world = resolve(v.value);
                else if (key == "robot")
                    p.robot = resolve(v.value);
                else if (key == "model")
                    p.model = resolve(v.value);
                else if (key == "objective")
                {
                    if (v.value != "length")
                        fail(v.line, "objective '" + v.value + "' is not supported (only: length)");
                    p.objective = v.value;
                }
                else if (key == "objective.threshold")
                    p.objectiveThreshold = number(v, key);
                else if (key == "threshold")
                {
                    p.threshold = number(v, key);
                    if (p.threshold < 0)
                        fail(v.line, "threshold must be >= 0");
                }
                else if (key == "statespace")
                {
                    const std::string s = lower(v.value);
                    if (s != "se2" && s != "realvector2")
                        fail(v.line, "statespace '" + v.value + "' is not supported (known: se2, realvector2; OMPL.app's dubins/reedsshepp are not)");
                    p.statespace = s;
                }
                else if (key == "resolution")
                {
                    p.resolution = number(v, key);
                    if (p.resolution <= 0)
                        fail(v.line, "resolution must be > 0 (metres per planning cell)");
                }
                else if (key == "corner_cutting")
                    p.cornerCutting = integer(v, key, 0, 1) == 1;
                else if (key == "turningradius" || key == "control" || key == "solution_length")
                    fail(v.line, "'" + key + "' (OMPL.app: car/control problems) is not supported");
                else if (key.rfind("start.", 0) == 0)
                    pose(p.start, key.substr(6));
                else if (key.rfind("goal.", 0) == 0)
                    pose(p.goal, key.substr(5));
                else if (key.rfind("volume.", 0) == 0)
                    volume_[key] = number(v, key);
                else if (key.rfind("generate.", 0) == 0)
                {
                    if (!p.generate)
                        p.generate = ProblemConfig::Generate{};
                    if (key == "generate.kind")
                    {
                        if (v.value != "grid2d" && v.value != "maze2d" && v.value != "se2" &&
                            !isHardWorldKind(v.value))
                            fail(v.line, "generate.kind '" + v.value +
                                             "' (known: grid2d, maze2d, se2; SE(2) worlds with one far query each: "
                                             "rooms, corridors, clutter)");
                        p.generate->kind = v.value;
                    }
                    else if (key == "generate.size")
                        p.generate->size = static_cast<int>(integer(v, key, 8, 1024));
                    else if (key == "generate.count")
                        p.generate->count = static_cast<int>(integer(v, key, 1, 100000));
                    else if (key == "generate.min_expansions")
                        p.generate->minExpansions = integer(v, key, 0, 100000000);
                    else
                        p.generate->seed = static_cast<unsigned long long>(integer(v, key, 0, (1LL << 62)));
                }
            }

            void finishProblem()
            {
                if (!problem_)
                    return;
                ProblemConfig &p = *problem_;
                const int L = p.line;
                if (!volume_.empty())
                {
                    if (volume_.size() != 4)
                        fail(L, "[problem] volume needs all of volume.min.x, volume.min.y, volume.max.x, volume.max.y");
                    PoseSpec lo{volume_["volume.min.x"], volume_["volume.min.y"], 0, false};
                    PoseSpec hi{volume_["volume.max.x"], volume_["volume.max.y"], 0, false};
                    if (!(lo.x < hi.x && lo.y < hi.y))
                        fail(L, "[problem] volume: min must be below max");
                    p.volume = std::make_pair(lo, hi);
                }
                volume_.clear();
                if (p.generate)
                {
                    if (p.generate->kind.empty())
                        fail(L, "[problem] generate.kind is required for a generated problem set");
                    if (p.start || p.goal || !p.world.empty())
                        fail(L, "[problem] a generated problem set takes no world, start or goal");
                    const bool hardWorld = isHardWorldKind(p.generate->kind);
                    if (p.generate->minExpansions > 0 && !hardWorld)
                        fail(L, "[problem] generate.min_expansions applies to rooms, corridors and clutter only");
                    const bool se2World = p.generate->kind == "se2" || hardWorld;
                    if (!se2World && p.statespace == "se2" && !seen_.count("statespace"))
                        p.statespace = "realvector2";
                }
                else
                {
                    if (p.world.empty())
                        fail(L, "[problem] world is required (a map: .yaml, .pgm, .png or MovingAI .map)");
                    for (auto *pose : {&p.start, &p.goal})
                    {
                        const char *which = pose == &p.start ? "start" : "goal";
                        if (!*pose)
                            fail(L, std::string("[problem] ") + which + ".x and " + which + ".y are required");
                        if (p.statespace == "se2" && !(*pose)->hasTheta)
                            fail(L, std::string("[problem] ") + which + ".theta is required for an SE(2) problem");
                    }
                    if (!seen_.count("start.x") || !seen_.count("start.y") || !seen_.count("goal.x") || !seen_.count("goal.y"))
                        fail(L, "[problem] start.x, start.y, goal.x and goal.y are all required");
                }
                if (p.cornerCutting && p.statespace == "se2")
                    fail(L, "[problem] corner_cutting applies to 2D grid problems (statespace = realvector2), not SE(2)");
                if (p.name.empty())
                    p.name = p.generate ? p.generate->kind + "_" + std::to_string(p.generate->size)
                                        : std::filesystem::path(p.world).stem().string();
                cfg_.problems.push_back(std::move(p));
                problem_.reset();
            }

            void benchmarkKey(const std::string &key, const CfgValue &v)
            {
                BenchmarkSettings &b = cfg_.benchmark;
                if (!benchSeen_.insert(key).second)
                    fail(v.line, "'" + key + "' given twice in this section");
                if (key == "time_limit")
                {
                    b.timeLimit = number(v, key);
                    if (b.timeLimit <= 0)
                        fail(v.line, "time_limit must be > 0 seconds");
                }
                else if (key == "mem_limit")
                {
                    b.memLimit = number(v, key);
                    if (b.memLimit <= 0)
                        fail(v.line, "mem_limit must be > 0 MB");
                }
                else if (key == "run_count")
                    b.runCount = static_cast<unsigned>(integer(v, key, 1, 1000000));
                else if (key == "output")
                    b.output = resolve(v.value);
                else if (key == "save_paths")
                {
                    if (v.value != "none" && v.value != "all" && v.value != "shortest" && v.value != "best")
                        fail(v.line, "save_paths '" + v.value + "' (known: none, all, shortest, best)");
                    b.savePaths = v.value;
                }
                else if (key == "simplify")
                {
                    if (v.value != "0" && v.value != "1")
                        fail(v.line, "simplify must be 0 or 1 (as OMPL.app's lexical_cast<bool>), got '" + v.value + "'");
                    b.simplify = v.value == "1";
                }
                else if (key == "plugins")
                {
                    std::stringstream ss(v.value);
                    std::string item;
                    while (std::getline(ss, item, ':'))
                        if (!trim(item).empty())
                            b.plugins.push_back(resolve(trim(item)));
                }
                else
                    fail(v.line, "unknown [benchmark] key '" + key +
                                     "' (known: time_limit, mem_limit, run_count, output, save_paths, simplify, plugins)");
            }

            // Maps, not scans: a 4 MiB cfg of 400,000 parameter lines must parse in linear time.
            PlannerConfig &instanceOf(const std::string &planner, int line)
            {
                const auto it = lastInstance_.find(planner);
                return it != lastInstance_.end() ? cfg_.planners[it->second] : newInstance(planner, line);
            }
            PlannerConfig &newInstance(const std::string &planner, int line)
            {
                PlannerConfig pc;
                pc.key = planner;
                pc.line = line;
                // problem.* lines given before any instance exists belong to the first one created.
                pc.context = std::move(pendingContext_);
                pendingContext_.clear();
                cfg_.planners.push_back(std::move(pc));
                lastInstance_[planner] = cfg_.planners.size() - 1;
                paramLines_.emplace_back();
                return cfg_.planners.back();
            }
            void checkKnown(const std::string &planner, int line) const
            {
                if (!known_.count(planner))
                    fail(line, "unknown planner '" + planner + "' (known: " + joinKnown(knownList_) + ")");
            }

            void plannerKey(const std::string &key, const CfgValue &v)
            {
                if (key.rfind("problem.", 0) == 0)
                {
                    const std::string k = key.substr(8);
                    if (k.empty())
                        fail(v.line, "empty problem parameter name");
                    if (cfg_.planners.empty())
                        pendingContext_.emplace_back(k, v);
                    else
                        cfg_.planners.back().context.emplace_back(k, v);
                    return;
                }
                const auto dot = key.find('.');
                if (dot == std::string::npos)
                {
                    checkKnown(key, v.line);
                    if (!v.value.empty())
                        fail(v.line, "'" + key + "=' creates a planner and takes no value (parameters: " + key + ".<param>=value)");
                    newInstance(key, v.line);
                    return;
                }
                const std::string planner = key.substr(0, dot), param = key.substr(dot + 1);
                checkKnown(planner, v.line);
                if (param.empty())
                    fail(v.line, "empty parameter name after '" + planner + ".'");
                PlannerConfig &pc = instanceOf(planner, v.line);
                if (param == "name")
                {
                    if (v.value.empty())
                        fail(v.line, planner + ".name needs a value");
                    pc.name = v.value;
                    return;
                }
                const auto first = paramLines_[static_cast<std::size_t>(&pc - cfg_.planners.data())].emplace(param, v.line);
                if (!first.second)
                    fail(v.line, "'" + key + "' set twice for the same instance (first on line " +
                                     std::to_string(first.first->second) + ")");
                // File parameters of this library's planners are relative to the cfg, like world/robot.
                if (param == "model" || param == "calibration")
                {
                    CfgValue resolved = v;
                    resolved.value = resolve(v.value);
                    pc.params.emplace_back(param, resolved);
                    return;
                }
                pc.params.emplace_back(param, v);
            }

            std::string source_, baseDir_;
            std::map<std::string, std::size_t> lastInstance_;         // planner key -> its last instance
            std::vector<std::map<std::string, int>> paramLines_;      // per instance: parameter -> first line
            std::set<std::string> known_;
            std::vector<std::string> knownList_;
            std::optional<ProblemConfig> problem_;
            std::map<std::string, double> volume_;
            std::set<std::string> seen_, benchSeen_;
            std::vector<std::pair<std::string, CfgValue>> pendingContext_;
        };
    }  // namespace

    BenchmarkConfig parseBenchmarkConfig(const std::string &text, const std::string &sourceName, const std::string &baseDir,
                                         const std::vector<std::string> &knownPlanners)
    {
        Parser p(sourceName, baseDir, knownPlanners);
        BenchmarkConfig cfg = p.parse(text);
        cfg.path = sourceName;
        if (cfg.benchmark.output.empty() || std::filesystem::path(cfg.benchmark.output).extension() != ".log")
        {
            // OMPL.app: output is a directory; the log is <output>/<cfg stem>.log (default: beside the cfg).
            const auto dir = cfg.benchmark.output.empty() ? std::filesystem::path(baseDir) : std::filesystem::path(cfg.benchmark.output);
            cfg.benchmark.output = (dir / (std::filesystem::path(sourceName).stem().string() + ".log")).string();
        }
        return cfg;
    }

    std::string readBenchmarkConfigText(const std::string &path)
    {
        return readInputFile(path, "benchmark config", MAX_CFG_BYTES);
    }

    bool isHardWorldKind(const std::string &kind)
    {
        return kind == "rooms" || kind == "corridors" || kind == "clutter";
    }

    BenchmarkConfig readBenchmarkConfig(const std::string &path, const std::vector<std::string> &knownPlanners)
    {
        const auto dir = std::filesystem::path(path).parent_path();
        return parseBenchmarkConfig(readBenchmarkConfigText(path), path, dir.empty() ? "." : dir.string(), knownPlanners);
    }
}  // namespace avin::planning
