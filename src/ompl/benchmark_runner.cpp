#include "avin/ompl/benchmark_runner.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/String.h>

#include "avin/data/dataset.h"
#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/footprint.h"
#include "avin/grid/map_io.h"
#include "avin/grid/random.h"
#include "avin/ompl/footprint_motion_validator.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/footprint_validity_checker.h"
#include "avin/ompl/lattice_astar.h"
#include "avin/ompl/plugin.h"
#include "avin/search/focal_bound.h"
#include "avin/search/se2_lattice.h"
#include "benchmark_worlds.h"

#ifndef AVIN_VERSION
#define AVIN_VERSION "0.1.0"
#endif

extern char **environ;

namespace avin::planning
{
    namespace ob = ompl::base;
    namespace og = ompl::geometric;
    namespace fs = std::filesystem;

    const char *avinVersion()
    {
        return AVIN_VERSION;
    }

    namespace
    {
        const double NaN = std::numeric_limits<double>::quiet_NaN();

        std::string trim(const std::string &s)
        {
            const auto b = s.find_first_not_of(" \t\r\n");
            if (b == std::string::npos)
                return "";
            return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
        }
        std::string lower(std::string s)
        {
            std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            return s;
        }
        [[noreturn]] void fail(const std::string &source, int line, const std::string &what)
        {
            throw InputError(source, line > 0 ? "line " + std::to_string(line) : "", what);
        }
        /** Letters, digits, '.', '-', '_' kept; anything else becomes '_' (file and experiment names). */
        std::string sanitize(const std::string &s)
        {
            std::string out;
            for (unsigned char c : s)
                out += (std::isalnum(c) || c == '.' || c == '-' || c == '_') ? static_cast<char>(c) : '_';
            return out.empty() ? "problem" : out;
        }
        std::string fmt(double v, int precision = 3)
        {
            std::ostringstream o;
            o << std::setprecision(precision) << std::fixed << v;
            return o.str();
        }
        std::string num(double v)
        {
            return ompl::toString(v);
        }
        std::string omplVersion()
        {
            return std::to_string(OMPL_MAJOR_VERSION) + "." + std::to_string(OMPL_MINOR_VERSION) + "." +
                   std::to_string(OMPL_PATCH_VERSION);
        }

        double median(std::vector<double> v)
        {
            if (v.empty())
                return NaN;
            std::sort(v.begin(), v.end());
            const std::size_t n = v.size();
            return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
        }
        bool getDouble(const std::map<std::string, std::string> &run, const std::string &key, double &out)
        {
            const auto it = run.find(key);
            if (it == run.end() || it->second.empty())
                return false;
            char *end = nullptr;
            const double d = std::strtod(it->second.c_str(), &end);
            if (end == it->second.c_str() || !std::isfinite(d))
                return false;
            out = d;
            return true;
        }

        /** The [benchmark] plugins line of a cfg, resolved against its directory (read before the
         *  cfg is parsed, because the plugins' planner keys must be known to parse [planner]). */
        std::vector<std::string> scanPluginLine(const std::string &path)
        {
            std::istringstream in(readBenchmarkConfigText(path));
            std::vector<std::string> out;
            const fs::path dir = fs::path(path).parent_path();
            std::string raw, section;
            while (std::getline(in, raw))
            {
                const auto hash = raw.find('#');
                const std::string line = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
                if (line.empty())
                    continue;
                if (line.front() == '[' && line.back() == ']')
                {
                    section = lower(trim(line.substr(1, line.size() - 2)));
                    continue;
                }
                const auto eq = line.find('=');
                if (section != "benchmark" || eq == std::string::npos || trim(line.substr(0, eq)) != "plugins")
                    continue;
                for (const auto &p : splitPluginList(trim(line.substr(eq + 1))))
                    out.push_back(fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string());
            }
            return out;
        }

        /** Runs @p argv (no shell), output to @p logFile; returns the exit status (-1: could not run). */
        int runProcess(const std::vector<std::string> &argv, const std::string &logFile)
        {
            posix_spawn_file_actions_t actions;
            posix_spawn_file_actions_init(&actions);
            posix_spawn_file_actions_addopen(&actions, 1, logFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            posix_spawn_file_actions_adddup2(&actions, 1, 2);
            posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
            std::vector<char *> args;
            for (const auto &a : argv)
                args.push_back(const_cast<char *>(a.c_str()));
            args.push_back(nullptr);
            pid_t pid = 0;
            const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
            posix_spawn_file_actions_destroy(&actions);
            if (rc != 0)
                return -1;
            int status = 0;
            while (waitpid(pid, &status, 0) < 0)
                if (errno != EINTR)
                    return -1;
            return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        }
        std::string tailOf(const std::string &file, std::size_t maxBytes = 2000)
        {
            std::ifstream in(file, std::ios::binary);
            std::stringstream ss;
            ss << in.rdbuf();
            std::string s = ss.str();
            return s.size() > maxBytes ? "..." + s.substr(s.size() - maxBytes) : s;
        }

        /** ompl::tools::Benchmark whose log has a correct version line (OMPL 1.5.2 writes
         *  "OMPL version " with an empty version: its config.h has OMPL_VERSION ""). */
        class VersionedBenchmark : public ompl::tools::Benchmark
        {
        public:
            using Benchmark::Benchmark;
            bool saveResultsToStream(std::ostream &out) const override
            {
                std::ostringstream buffer;
                if (!Benchmark::saveResultsToStream(buffer))
                    return false;
                std::string text = buffer.str();
                const std::string versionLine = "OMPL version " + omplVersion();
                const auto eol = text.find('\n');
                const std::string first = text.substr(0, eol);
                if (first.rfind("OMPL version", 0) == 0)
                {
                    if (trim(first.substr(12)).empty())
                        text = versionLine + text.substr(eol == std::string::npos ? text.size() : eol);
                }
                else
                    text = versionLine + "\n" + text;
                out << text;
                return static_cast<bool>(out);
            }
        };

        /** Travel [m] of the farthest wheel-box point between two poses of the FCL re-check. */
        constexpr double RECHECK_STEP_M = 0.002;

        /** Re-checks solution paths independently of the planner and of the problem's motion validator:
         *  SE(2) with the FCL checker at every path state and at poses along every segment
         *  (StateSpace::interpolate) spaced so that no point of a wheel box moves more than
         *  RECHECK_STEP_M (2 mm, base translation + arc at the footprint's reach) between two checked
         *  poses; 2D with the exact cell walk. */
        class PathChecker
        {
        public:
            explicit PathChecker(const BenchmarkProblem &p) : si_(p.setup->getSpaceInformation())
            {
                if (p.world)
                {
                    fcl_ = std::dynamic_pointer_cast<FootprintValidityChecker>(si_->getStateValidityChecker());
                    reach_ = p.world->footprint.reach();
                    column_ = "fcl valid BOOLEAN";
                }
                else
                {
                    grid_ = std::dynamic_pointer_cast<GridMotionValidator>(si_->getMotionValidator());
                    column_ = "segment valid BOOLEAN";
                }
            }
            const std::string &column() const
            {
                return column_;
            }
            bool available() const
            {
                return fcl_ || grid_;
            }
            bool check(const og::PathGeometric &path) const
            {
                const std::size_t n = path.getStateCount();
                ob::State *tmp = fcl_ ? si_->allocState() : nullptr;
                bool ok = n > 0;
                for (std::size_t i = 0; i < n && ok; ++i)
                {
                    const ob::State *s = path.getState(i);
                    if (!(fcl_ ? fcl_->isValid(s) : si_->isValid(s)))
                        ok = false;
                    else if (i > 0 && fcl_)
                        ok = fclSegmentFree(path.getState(i - 1), s, tmp);
                    else if (i > 0)
                    {
                        const auto *ra = path.getState(i - 1)->as<ob::RealVectorStateSpace::StateType>();
                        const auto *rb = s->as<ob::RealVectorStateSpace::StateType>();
                        ok = grid_->segmentFree(ra->values[0], ra->values[1], rb->values[0], rb->values[1]);
                    }
                }
                if (tmp != nullptr)
                    si_->freeState(tmp);
                return ok;
            }

        private:
            /** FCL at the interior poses of a -> b, at most RECHECK_STEP_M of wheel-box travel apart. */
            bool fclSegmentFree(const ob::State *a, const ob::State *b, ob::State *tmp) const
            {
                const auto *sa = a->as<ob::SE2StateSpace::StateType>();
                const auto *sb = b->as<ob::SE2StateSpace::StateType>();
                const double dxy = std::hypot(sb->getX() - sa->getX(), sb->getY() - sa->getY());
                const double dyaw = std::abs(std::remainder(sb->getYaw() - sa->getYaw(), 2.0 * M_PI));
                const double travel = dxy + reach_ * dyaw;  // bound on any box point's path length
                if (!std::isfinite(travel))
                    return false;
                const double steps = std::ceil(travel / RECHECK_STEP_M);
                if (steps > 1e8)
                    return false;  // a 200 km segment: not a solution of these maps
                const auto count = static_cast<unsigned long>(std::max(1.0, steps));
                const auto &space = si_->getStateSpace();
                for (unsigned long k = 1; k < count; ++k)
                {
                    space->interpolate(a, b, static_cast<double>(k) / static_cast<double>(count), tmp);
                    if (!fcl_->isValid(tmp))
                        return false;
                }
                return true;
            }

            ob::SpaceInformationPtr si_;
            std::shared_ptr<FootprintValidityChecker> fcl_;
            double reach_{0.0};
            std::shared_ptr<GridMotionValidator> grid_;
            std::string column_;
        };

        std::string poseText(const double *p, bool se2)
        {
            return "(" + fmt(p[0]) + ", " + fmt(p[1]) + (se2 ? ", " + fmt(p[2]) : std::string()) + ")";
        }
    }  // namespace

    // ---------------------------------------------------------------------------------------------

    BenchmarkConfig loadBenchmarkConfig(const std::string &path, PlannerRegistry &registry,
                                        const BenchmarkRunOptions &options)
    {
        std::vector<std::string> plugins = options.plugins;
        const auto fromCfg = scanPluginLine(path);
        plugins.insert(plugins.end(), fromCfg.begin(), fromCfg.end());
        if (options.pluginsFromEnvironment)
        {
            const auto env = pluginFilesFromEnvironment();
            plugins.insert(plugins.end(), env.begin(), env.end());
        }
        loadPlannerPlugins(plugins, registry);
        return readBenchmarkConfig(path, registry.keys());
    }

    std::vector<std::string> logFileNames(const std::string &cfgLog, const std::vector<std::string> &instanceNames)
    {
        if (instanceNames.size() == 1)
            return {cfgLog};
        const fs::path log(cfgLog);
        std::vector<std::string> out;
        for (const auto &n : instanceNames)
            out.push_back((log.parent_path() / (log.stem().string() + "_" + sanitize(n) + ".log")).string());
        return out;
    }

    std::vector<BenchmarkProblem> buildProblems(const ProblemConfig &pc, const std::string &source)
    {
        std::vector<BenchmarkProblem> out;
        const bool se2 = pc.statespace == "se2";
        const grid::Footprint footprint = pc.robot.empty() ? grid::Footprint::centauro() : grid::Footprint::loadYaml(pc.robot);
        const double se2Resolution = pc.resolution > 0 ? pc.resolution : 0.2;

        auto finish = [&](BenchmarkProblem &bp, const ob::SpaceInformationPtr &si, const ob::ScopedState<> &start,
                          const ob::ScopedState<> &goal, const std::string &what) {
            for (int k = 0; k < 2; ++k)
            {
                const ob::ScopedState<> &s = k == 0 ? start : goal;
                const double *p = k == 0 ? bp.start : bp.goal;
                const char *which = k == 0 ? "start" : "goal";
                if (!si->satisfiesBounds(s.get()))
                    fail(source, pc.line,
                         "[problem] " + what + ": " + which + " " + poseText(p, se2) + " is outside the map");
                if (!si->isValid(s.get()))
                    fail(source, pc.line,
                         "[problem] " + what + ": " + which + " " + poseText(p, se2) +
                             (se2 ? " is in collision (a wheel box overlaps an occupied cell at the planning resolution)"
                                  : " lies in an occupied cell"));
            }
            bp.setup = std::make_shared<og::SimpleSetup>(si);
            bp.setup->setStartAndGoalStates(start, goal, pc.threshold);
            auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
            if (pc.objectiveThreshold)
                objective->setCostThreshold(ob::Cost(*pc.objectiveThreshold));
            bp.setup->setOptimizationObjective(objective);
        };
        // Problem @p index of a generated set: <name>_<index>, zero-padded to the set's count.
        auto generatedProblem = [&pc](int index) {
            const int digits = static_cast<int>(std::to_string(std::max(0, pc.generate->count - 1)).size());
            std::ostringstream nm;
            nm << pc.name << "_" << std::setw(digits) << std::setfill('0') << index;
            BenchmarkProblem bp;
            bp.name = sanitize(nm.str());
            bp.config = &pc;
            bp.index = index;
            return bp;
        };
        // An SE(2) query between two lattice poses (cells, heading indices) of a footprint problem.
        auto finishLattice = [&finish](BenchmarkProblem &bp, const FootprintProblem &problem, int sx, int sy, int sh,
                                       int gx, int gy, int gh) {
            bp.world = problem.world();
            auto st = problem.latticeState(sx, sy, sh), gt = problem.latticeState(gx, gy, gh);
            LatticeFrame::readSE2(st.get(), bp.start[0], bp.start[1], bp.start[2]);
            LatticeFrame::readSE2(gt.get(), bp.goal[0], bp.goal[1], bp.goal[2]);
            finish(bp, problem.spaceInformation(), st, gt, bp.name);
        };

        if (pc.generate && isHardWorldKind(pc.generate->kind))
        {
            // Large generated worlds, one far query each (benchmark_worlds.h).
            const auto &g = *pc.generate;
            if (!se2)
                fail(source, pc.line, "[problem] generate.kind " + g.kind + " needs statespace se2");
            // World w = 0, 1, ... in turn; a world without a qualifying query (min_expansions) is
            // skipped, up to MAX_WORLDS_PER_PROBLEM worlds per problem wanted.
            constexpr int MAX_WORLDS_PER_PROBLEM = 4;
            for (int i = 0; static_cast<int>(out.size()) < g.count; ++i)
            {
                if (i >= MAX_WORLDS_PER_PROBLEM * g.count)
                    fail(source, pc.line,
                         "[problem] generate: only " + std::to_string(out.size()) + " of " + std::to_string(g.count) +
                             " worlds of " + std::to_string(i) + " have a far query with at least " +
                             std::to_string(g.minExpansions) + " A* expansions");
                BenchmarkProblem bp = generatedProblem(static_cast<int>(out.size()));
                FootprintWorldOptions wo;
                wo.resolution = se2Resolution;
                std::shared_ptr<FootprintProblem> problem;
                try
                {
                    grid::OccupancyGrid map = detail::generateHardWorld(g.kind, g.size, g.seed, i);
                    map.setFrame(se2Resolution, 0.0, 0.0);  // generated in cells, planned at the cfg's cell size
                    problem = std::make_shared<FootprintProblem>(map, footprint, wo);
                }
                catch (const std::exception &e)
                {
                    fail(source, pc.line, std::string("[problem] generate: ") + e.what());
                }
                LatticePose s, t;
                const std::uint64_t querySeed = grid::Rng::deriveSeed(g.seed ^ 0x5eedULL, static_cast<std::uint64_t>(i));
                if (!detail::pickFarQuery(*problem->world()->lattice, querySeed, s, t, g.minExpansions))
                    continue;
                finishLattice(bp, *problem, s.ix, s.iy, s.heading, t.ix, t.iy, t.heading);
                out.push_back(std::move(bp));
            }
            return out;
        }
        if (pc.generate)
        {
            const auto &g = *pc.generate;
            data::GenerateOptions go;
            go.kind = data::parseKind(g.kind);
            if ((go.kind == data::DatasetKind::SE2) != se2)
                fail(source, pc.line,
                     "[problem] generate.kind " + g.kind + " needs statespace " + (se2 ? "realvector2" : "se2"));
            go.size = g.size;
            go.numEnvironments = g.count;
            go.seed = g.seed;
            go.resolution = se2Resolution;
            go.footprint = footprint;
            go.threads = 0;
            go.cornerCutting = pc.cornerCutting;  // the tasks of that world (2D only; SE(2) refused by the parser)
            data::Dataset ds;
            try
            {
                ds = data::generateDataset(go);
            }
            catch (const std::exception &e)
            {
                fail(source, pc.line, std::string("[problem] generate: ") + e.what());
            }
            for (int i = 0; i < static_cast<int>(ds.environments.size()); ++i)
            {
                const data::Environment &env = ds.environments[i];
                BenchmarkProblem bp = generatedProblem(i);
                if (env.tasks.empty())
                    fail(source, pc.line, "[problem] generated environment " + std::to_string(i) + " has no task");
                const data::Pose &s = env.start, &t = env.tasks.front().goal;
                if (se2)
                {
                    FootprintWorldOptions wo;
                    wo.resolution = se2Resolution;
                    const FootprintProblem problem(env.map, footprint, wo);
                    finishLattice(bp, problem, s.x, s.y, s.h, t.x, t.y, t.h);
                }
                else
                {
                    auto problem = std::make_shared<Grid2DProblem>(env.map, pc.resolution, pc.cornerCutting);
                    bp.grid = problem->grid();
                    auto st = problem->cellState(s.x, s.y), gt = problem->cellState(t.x, t.y);
                    bp.start[0] = st->values[0];
                    bp.start[1] = st->values[1];
                    bp.goal[0] = gt->values[0];
                    bp.goal[1] = gt->values[1];
                    finish(bp, problem->spaceInformation(), st, gt, bp.name);
                }
                out.push_back(std::move(bp));
            }
            return out;
        }

        grid::OccupancyGrid map;
        try
        {
            map = grid::loadAnyMap(pc.world);
        }
        catch (const std::exception &e)
        {
            fail(source, pc.line, std::string("[problem] world: ") + e.what());
        }
        if (pc.volume)
        {
            // OMPL.app: the volume bounds the state space. Here it crops the map to the cells that
            // intersect it (so the lattice, the FCL world and the bounds agree).
            const auto &lo = pc.volume->first, &hi = pc.volume->second;
            const double r = map.resolution();
            // Clamped to just outside the map before the conversion: a volume of 1e300 m is a valid
            // double but no int (the cast would be undefined behaviour).
            const auto cell = [](double c, int limit) {
                return static_cast<int>(std::clamp(c, -1.0, static_cast<double>(limit) + 1.0));
            };
            const int x0 = cell(std::floor((lo.x - map.originX()) / r + 1e-9), map.width());
            const int y0 = cell(std::floor((lo.y - map.originY()) / r + 1e-9), map.height());
            const int x1 = cell(std::ceil((hi.x - map.originX()) / r - 1e-9), map.width());
            const int y1 = cell(std::ceil((hi.y - map.originY()) / r - 1e-9), map.height());
            const int cx0 = std::max(0, x0), cy0 = std::max(0, y0);
            const int cx1 = std::min(map.width(), x1), cy1 = std::min(map.height(), y1);
            if (cx1 <= cx0 || cy1 <= cy0)
                fail(source, pc.line, "[problem] volume does not overlap the map");
            map = map.crop(cx0, cy0, cx1 - cx0, cy1 - cy0);
        }
        BenchmarkProblem bp;
        bp.name = sanitize(pc.name);
        bp.config = &pc;
        bp.start[0] = pc.start->x;
        bp.start[1] = pc.start->y;
        bp.start[2] = pc.start->theta;
        bp.goal[0] = pc.goal->x;
        bp.goal[1] = pc.goal->y;
        bp.goal[2] = pc.goal->theta;
        try
        {
            if (se2)
            {
                FootprintWorldOptions wo;
                wo.resolution = se2Resolution;
                auto problem = std::make_shared<FootprintProblem>(map, footprint, wo);
                bp.world = problem->world();
                finish(bp, problem->spaceInformation(), problem->state(bp.start[0], bp.start[1], bp.start[2]),
                       problem->state(bp.goal[0], bp.goal[1], bp.goal[2]), bp.name);
            }
            else
            {
                auto problem = std::make_shared<Grid2DProblem>(map, pc.resolution, pc.cornerCutting);
                bp.grid = problem->grid();
                finish(bp, problem->spaceInformation(), problem->state(bp.start[0], bp.start[1]),
                       problem->state(bp.goal[0], bp.goal[1]), bp.name);
            }
        }
        catch (const InputError &)
        {
            throw;
        }
        catch (const std::exception &e)
        {
            fail(source, pc.line, std::string("[problem] ") + pc.name + ": " + e.what());
        }
        out.push_back(std::move(bp));
        return out;
    }

    // ---------------------------------------------------------------------------------------------

    namespace
    {
        /** Everything one experiment needs: the problem, its planners and their problem.* contexts. */
        struct Experiment
        {
            BenchmarkProblem problem;
            std::string log;
            std::unique_ptr<ProblemParameters> params;
            ProblemParameters::Snapshot baseline;
            std::vector<ob::PlannerPtr> planners;
            std::vector<const PlannerConfig *> plannerConfigs;
        };

        void addExperimentProperties(ompl::tools::Benchmark &b, const Experiment &e, const BenchmarkConfig &cfg)
        {
            const ProblemConfig &pc = *e.problem.config;
            const bool se2 = e.problem.world != nullptr;
            // Names are single words: ompl_benchmark_statistics joins the words of experiment
            // properties without a separator to make the column name.
            b.addExperimentParameter("avin_version", "TEXT", avinVersion());
            b.addExperimentParameter("ompl_version", "TEXT", omplVersion());
            b.addExperimentParameter("cfg", "TEXT", cfg.path);
            b.addExperimentParameter("statespace", "TEXT", pc.statespace);
            if (pc.generate)
            {
                b.addExperimentParameter("generate_kind", "TEXT", pc.generate->kind);
                b.addExperimentParameter("generate_size", "INTEGER", std::to_string(pc.generate->size));
                b.addExperimentParameter("generate_seed", "INTEGER", std::to_string(pc.generate->seed));
                b.addExperimentParameter("generate_index", "INTEGER", std::to_string(e.problem.index));
            }
            else
                b.addExperimentParameter("world", "TEXT", pc.world);
            const grid::OccupancyGrid &g = se2 ? e.problem.world->grid : *e.problem.grid;
            b.addExperimentParameter("resolution", "REAL", num(g.resolution()));
            b.addExperimentParameter("map_width", "INTEGER", std::to_string(g.width()));
            b.addExperimentParameter("map_height", "INTEGER", std::to_string(g.height()));
            if (se2)
                b.addExperimentParameter("robot", "TEXT", e.problem.world->footprint.name());
            const char *axes[3] = {"x", "y", "theta"};
            for (int k = 0; k < (se2 ? 3 : 2); ++k)
            {
                b.addExperimentParameter(std::string("start_") + axes[k], "REAL", num(e.problem.start[k]));
                b.addExperimentParameter(std::string("goal_") + axes[k], "REAL", num(e.problem.goal[k]));
            }
            b.addExperimentParameter("threshold", "REAL", num(pc.threshold));
        }

        std::string describeRun(const ompl::tools::Benchmark::RunProperties &run, const std::string &validColumn)
        {
            std::ostringstream o;
            double t = NaN, len = NaN, ex = NaN, solved = 0, valid = NaN, approx = 0;
            getDouble(run, "time REAL", t);
            getDouble(run, "solved BOOLEAN", solved);
            getDouble(run, "approximate solution BOOLEAN", approx);
            getDouble(run, "solution length REAL", len);
            const bool hasEx = getDouble(run, "expansions INTEGER", ex);
            const bool hasValid = getDouble(run, validColumn, valid);
            double status = -1;
            getDouble(run, "status ENUM", status);
            // ompl::base::PlannerStatus::StatusType
            static const char *names[] = {"unknown",   "invalid start", "invalid goal", "bad goal type", "timeout",
                                          "approximate", "exact",       "CRASH",        "abort"};
            const int si = static_cast<int>(status);
            const std::string other = si >= 0 && si < 9 ? names[si] : "no solution";
            o << std::left << std::setw(13) << (solved > 0 ? std::string("solved") : approx > 0 ? std::string("approximate") : other)
              << std::right << std::setw(8) << fmt(t) << " s";
            if (std::isfinite(len))
                o << "  length " << std::setw(8) << fmt(len);
            if (hasEx)
                o << "  expansions " << static_cast<long long>(ex);
            if (hasValid)
                o << "  " << (validColumn.rfind("fcl", 0) == 0 ? "FCL " : "segments ") << (valid > 0 ? "valid" : "INVALID");
            return o.str();
        }

        /** Collects the runs of one planner (on one problem, or on all instances of a section). */
        struct RunAccumulator
        {
            std::string label;
            unsigned runs{0}, solved{0}, valid{0}, checked{0};
            std::vector<double> times, lengths, expansions;

            void add(const std::map<std::string, std::string> &r, const std::string &validColumn)
            {
                ++runs;
                double v = 0, sol = 0;
                if (getDouble(r, "time REAL", v))
                    times.push_back(v);
                if (getDouble(r, "expansions INTEGER", v))
                    expansions.push_back(v);
                if (getDouble(r, "solved BOOLEAN", sol) && sol > 0)
                {
                    ++solved;
                    if (getDouble(r, "solution length REAL", v))
                        lengths.push_back(v);
                    if (getDouble(r, validColumn, v))
                    {
                        ++checked;
                        valid += v > 0 ? 1 : 0;
                    }
                }
            }
            PlannerRunSummary summary(const std::string &problem, const std::string &planner) const
            {
                PlannerRunSummary s;
                s.problem = problem;
                s.planner = planner;
                s.runs = runs;
                s.successPercent = runs == 0 ? 0.0 : 100.0 * solved / runs;
                s.medianTime = median(times);
                s.medianLength = median(lengths);
                s.medianExpansions = median(expansions);
                s.validPercent = checked == 0 ? NaN : 100.0 * valid / checked;
                return s;
            }
        };

        void writePath(const og::PathGeometric &path, const std::string &file)
        {
            og::PathGeometric p(path);
            p.interpolate();
            std::ostringstream o;
            p.printAsMatrix(o);
            writeFileAtomic(file, o.str());
        }
    }  // namespace

    namespace
    {
        /** True when @p s is valid UTF-8 (names go into the log and the SQLite database as text). */
        bool validUtf8(const std::string &s)
        {
            for (std::size_t i = 0; i < s.size(); ++i)
            {
                const auto c = static_cast<unsigned char>(s[i]);
                const std::size_t more = c < 0x80 ? 0 : (c & 0xe0) == 0xc0 && c >= 0xc2 ? 1 : (c & 0xf0) == 0xe0 ? 2
                                                 : (c & 0xf8) == 0xf0 && c <= 0xf4      ? 3
                                                                                        : 4;
                if (more == 4 || i + more >= s.size())
                    return false;
                for (std::size_t k = 0; k < more; ++k)
                    if ((static_cast<unsigned char>(s[++i]) & 0xc0) != 0x80)
                        return false;
            }
            return true;
        }

        /** What BENCHMARKING.md promises before the first run: every planner sets up on the first
         *  problem (so a missing or corrupt model, calibration or card is an error naming the cfg
         *  line, not a column of failed runs), every name is UTF-8, and every output folder exists
         *  and is writable. */
        void preflight(std::vector<Experiment> &experiments, const std::string &source)
        {
            Experiment &first = experiments.front();
            for (std::size_t k = 0; k < first.planners.size(); ++k)
            {
                const auto &planner = first.planners[k];
                const int line = first.plannerConfigs[k]->line;
                if (!validUtf8(planner->getName()))
                    throw InputError(source, "line " + std::to_string(line), "planner name is not valid UTF-8");
                auto *discrete = dynamic_cast<DiscreteSearchPlanner *>(planner.get());
                if (!discrete)
                    continue;
                planner->setProblemDefinition(first.problem.setup->getProblemDefinition());
                planner->setup();
                if (!discrete->getSetupError().empty())
                    throw InputError(source, "line " + std::to_string(line),
                                     planner->getName() + ": " + discrete->getSetupError());
            }
            for (const auto &e : experiments)
            {
                if (!validUtf8(e.problem.name))
                    throw InputError(source, "line " + std::to_string(e.problem.config->line), "problem name is not valid UTF-8");
                const fs::path dir = fs::path(e.log).parent_path().empty() ? fs::path(".") : fs::path(e.log).parent_path();
                std::error_code ec;
                fs::create_directories(dir, ec);
                if (ec || !fs::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0)
                    throw InputError(source, "[benchmark] output",
                                     "cannot write into the output folder '" + dir.string() + "'" +
                                         (ec ? ": " + ec.message() : std::string()));
            }
        }
    }  // namespace

    BenchmarkReport runBenchmark(const BenchmarkConfig &cfg, const PlannerRegistry &registry,
                                 const BenchmarkRunOptions &options)
    {
        BenchmarkReport report;
        std::ostream *out = options.out;
        const std::string &source = cfg.path;
        const double timeLimit = options.timeLimit.value_or(cfg.benchmark.timeLimit);
        const unsigned runCount = options.runCount.value_or(cfg.benchmark.runCount);
        const std::string cfgLog = options.output.empty() ? cfg.benchmark.output : options.output;
        if (!(timeLimit > 0) || runCount == 0)
            throw InputError(source, "", "time limit and run count must be positive");
        for (const auto &plugin : cfg.benchmark.plugins)
        {
            std::error_code ec;
            const std::string c = fs::canonical(plugin, ec).string();
            const auto &loaded = registry.pluginFiles();
            if (ec || std::find(loaded.begin(), loaded.end(), c) == loaded.end())
                throw InputError(source, "", "[benchmark] plugin '" + plugin +
                                                 "' is not loaded into the registry (read the cfg with loadBenchmarkConfig)");
        }

        // 1. Every problem, planner, parameter and problem.* line is checked before the first run.
        std::vector<Experiment> experiments;
        for (const auto &pc : cfg.problems)
            for (auto &bp : buildProblems(pc, source))
            {
                Experiment e;
                e.problem = std::move(bp);
                experiments.push_back(std::move(e));
            }
        {
            std::set<std::string> used;
            for (auto &e : experiments)
            {
                std::string n = e.problem.name;
                for (int k = 2; used.count(n); ++k)
                    n = e.problem.name + "_" + std::to_string(k);
                e.problem.name = n;
                used.insert(n);
            }
        }
        std::vector<std::string> names;
        for (const auto &e : experiments)
            names.push_back(e.problem.name);
        const auto logs = logFileNames(cfgLog, names);
        for (std::size_t i = 0; i < experiments.size(); ++i)
        {
            Experiment &e = experiments[i];
            e.log = logs[i];
            const auto &si = e.problem.setup->getSpaceInformation();
            e.params = std::make_unique<ProblemParameters>(si, e.problem.setup->getOptimizationObjective());
            for (const auto &kv : e.problem.config->context)
                e.params->set(kv.first, kv.second.value, source, kv.second.line);
            e.baseline = e.params->save();
            for (const auto &plc : cfg.planners)
            {
                e.planners.push_back(configurePlanner(registry, plc, si, source));
                // The problem's model (cfg key `model`) goes to planners that take one and were not
                // given their own.
                const bool ownModel = std::any_of(plc.params.begin(), plc.params.end(),
                                                  [](const auto &kv) { return kv.first == "model"; });
                if (!ownModel && !e.problem.config->model.empty() && e.planners.back()->params().hasParam("model"))
                    setPlannerParameter(*e.planners.back(), "model", e.problem.config->model, source, plc.line);
                e.plannerConfigs.push_back(&plc);
                for (const auto &kv : plc.context)
                    e.params->set(kv.first, kv.second.value, source, kv.second.line);
                e.params->restore(e.baseline);
            }
        }
        if (experiments.empty())
            throw InputError(source, "", "no problem to benchmark");
        preflight(experiments, source);
        const bool anyPlannerNameClash = [&] {
            std::set<std::string> n;
            for (const auto &p : experiments.front().planners)
                if (!n.insert(p->getName()).second)
                    return true;
            return false;
        }();
        if (anyPlannerNameClash && out)
            *out << "note: several planner instances share a name; give them <planner>.name = ... to tell them apart\n";

        // 2. Run.
        std::map<std::pair<std::size_t, std::size_t>, RunAccumulator> sections;  // (section, planner)
        std::map<std::size_t, int> sectionInstances;
        std::map<std::size_t, std::string> sectionNames;
        const std::size_t totalRuns = experiments.size() * cfg.planners.size() * runCount;
        std::size_t runsDone = 0;
        for (std::size_t ei = 0; ei < experiments.size(); ++ei)
        {
            Experiment &e = experiments[ei];
            og::SimpleSetup &ss = *e.problem.setup;
            VersionedBenchmark benchmark(ss, e.problem.name);
            addExperimentProperties(benchmark, e, cfg);
            std::map<const ob::Planner *, std::size_t> index;
            for (std::size_t k = 0; k < e.planners.size(); ++k)
            {
                benchmark.addPlanner(e.planners[k]);
                index[e.planners[k].get()] = k;
            }
            const PathChecker checker(e.problem);
            struct Best
            {
                double length{std::numeric_limits<double>::infinity()};
                std::shared_ptr<og::PathGeometric> path;
            };
            std::vector<Best> best(e.planners.size());
            unsigned runOfPlanner = 0;
            std::size_t plannerIndex = 0;

            benchmark.setPlannerSwitchEvent([&](const ob::PlannerPtr &planner) {
                plannerIndex = index.at(planner.get());
                runOfPlanner = 0;
                e.params->restore(e.baseline);
                for (const auto &kv : e.plannerConfigs[plannerIndex]->context)
                    e.params->set(kv.first, kv.second.value, source, kv.second.line);
            });
            benchmark.setPostRunEvent([&](const ob::PlannerPtr &planner, ompl::tools::Benchmark::RunProperties &run) {
                const auto &pdef = ss.getProblemDefinition();
                std::shared_ptr<og::PathGeometric> path;
                if (pdef->hasSolution())
                    path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
                if (path && checker.available())
                    run[checker.column()] = checker.check(*path) ? "1" : "0";
                const bool exact = pdef->hasExactSolution();
                if (path && exact)
                {
                    const double len = path->length();
                    if (cfg.benchmark.savePaths == "all")
                    {
                        const fs::path log(e.log);
                        const std::string file = (log.parent_path() / (log.stem().string() + "_" + sanitize(planner->getName()) +
                                                                        "_" + std::to_string(runOfPlanner) + ".path"))
                                                     .string();
                        writePath(*path, file);
                        report.paths.push_back(file);
                    }
                    else if ((cfg.benchmark.savePaths == "shortest" || cfg.benchmark.savePaths == "best") &&
                             len < best[plannerIndex].length)
                    {
                        best[plannerIndex].length = len;
                        best[plannerIndex].path = std::make_shared<og::PathGeometric>(*path);
                    }
                }
                ++runsDone;
                if (out)
                {
                    *out << "[" << std::setw(static_cast<int>(std::to_string(totalRuns).size())) << runsDone << "/"
                         << totalRuns << "] " << e.problem.name << "  " << std::left << std::setw(16) << planner->getName()
                         << std::right << " run " << runOfPlanner + 1 << "/" << runCount << ": "
                         << describeRun(run, checker.column()) << std::endl;
                }
                ++runOfPlanner;
            });

            if (out)
                *out << "experiment " << ei + 1 << "/" << experiments.size() << ": " << e.problem.name << " ("
                     << e.problem.config->statespace << ", " << e.planners.size() << " planners x " << runCount
                     << " runs, " << timeLimit << " s each) -> " << e.log << std::endl;
            ompl::tools::Benchmark::Request req(timeLimit, cfg.benchmark.memLimit, runCount, 0.1,
                                                /*displayProgress=*/false, /*saveConsoleOutput=*/false,
                                                cfg.benchmark.simplify);
            benchmark.benchmark(req);
            e.params->restore(e.baseline);

            std::ostringstream logText;
            if (!benchmark.saveResultsToStream(logText))
                throw Error("benchmark " + e.problem.name + ": no results to save");
            std::error_code ec;
            if (!fs::path(e.log).parent_path().empty())
                fs::create_directories(fs::path(e.log).parent_path(), ec);
            writeFileAtomic(e.log, logText.str());
            report.logs.push_back(e.log);

            for (std::size_t k = 0; k < best.size(); ++k)
                if (best[k].path)
                {
                    const fs::path log(e.log);
                    const std::string file =
                        (log.parent_path() / (log.stem().string() + "_" + sanitize(e.planners[k]->getName()) + ".path")).string();
                    writePath(*best[k].path, file);
                    report.paths.push_back(file);
                }

            // Summary rows from the recorded runs: per instance, and accumulated per [problem] section.
            const auto &data = benchmark.getRecordedExperimentData();
            const std::size_t section = static_cast<std::size_t>(e.problem.config - cfg.problems.data());
            for (std::size_t k = 0; k < data.planners.size(); ++k)
            {
                RunAccumulator one;
                for (const auto &r : data.planners[k].runs)
                    one.add(r, checker.column());
                report.instanceSummary.push_back(one.summary(e.problem.name, e.planners[k]->getName()));
                auto &acc = sections[{section, k}];
                for (const auto &r : data.planners[k].runs)
                    acc.add(r, checker.column());
                if (acc.label.empty())
                    acc.label = e.planners[k]->getName();
            }
            ++sectionInstances[section];
            sectionNames[section] = e.problem.name;
        }
        for (auto &kv : sections)
        {
            const std::size_t sec = kv.first.first;
            const int n = sectionInstances[sec];
            const std::string name = n == 1 ? sectionNames[sec]
                                            : sanitize(cfg.problems[sec].name) + " (" + std::to_string(n) + ")";
            report.summary.push_back(kv.second.summary(name, kv.second.label));
        }

        // 3. Database and plots.
        const fs::path logPath(cfgLog);
        const std::string stem = (logPath.parent_path() / logPath.stem()).string();
        if (!options.statisticsProgram.empty())
        {
            const std::string db = stem + ".db", tmp = stem + ".db.tmp", out1 = stem + ".statistics.txt";
            std::error_code ec;
            fs::remove(tmp, ec);
            // "--" ends the options: a log named "-v.log" stays a file name.
            std::vector<std::string> argv{options.statisticsProgram, "-d", tmp, "--"};
            argv.insert(argv.end(), report.logs.begin(), report.logs.end());
            const int rc = runProcess(argv, out1);
            if (rc != 0)
            {
                const std::string tail = tailOf(out1);
                fs::remove(tmp, ec);
                throw Error(options.statisticsProgram + (rc < 0 ? ": cannot run" : ": failed with status " + std::to_string(rc)) +
                            " on " + std::to_string(report.logs.size()) + " log(s): " + tail);
            }
            fs::rename(tmp, db, ec);
            if (ec)
                throw Error(db + ": cannot rename the database into place: " + ec.message());
            fs::remove(out1, ec);
            report.database = db;

            if (!options.plotScript.empty())
            {
                const std::string out2 = stem + ".plots.txt";
                const int prc = runProcess({options.python, options.plotScript, "--prefix=" + stem, "--", db}, out2);
                const std::string text = tailOf(out2, 100000);
                fs::remove(out2, ec);
                if (prc != 0)
                    report.warnings.push_back("plotting failed (" + options.plotScript + ", status " + std::to_string(prc) +
                                              "): " + (text.size() > 2000 ? text.substr(text.size() - 2000) : text));
                else
                {
                    std::istringstream lines(text);
                    std::string l;
                    while (std::getline(lines, l))
                        if (l.rfind("wrote ", 0) == 0)
                            report.plots.push_back(l.substr(6));
                }
            }
        }
        return report;
    }

    std::string formatSummary(const std::vector<PlannerRunSummary> &summary)
    {
        std::size_t wp = 7, wq = 7;
        for (const auto &s : summary)
        {
            wp = std::max(wp, s.problem.size());
            wq = std::max(wq, s.planner.size());
        }
        auto cell = [](double v, int precision, const char *suffix = "") {
            return std::isfinite(v) ? fmt(v, precision) + suffix : std::string("-");
        };
        std::ostringstream o;
        o << std::left << std::setw(static_cast<int>(wp)) << "problem" << "  " << std::setw(static_cast<int>(wq)) << "planner"
          << std::right << "  " << std::setw(4) << "runs" << "  " << std::setw(8) << "success" << "  " << std::setw(10)
          << "time [s]" << "  " << std::setw(10) << "length [m]" << "  " << std::setw(10) << "expansions" << "  "
          << std::setw(7) << "valid" << "\n";
        for (const auto &s : summary)
            o << std::left << std::setw(static_cast<int>(wp)) << s.problem << "  " << std::setw(static_cast<int>(wq))
              << s.planner << std::right << "  " << std::setw(4) << s.runs << "  " << std::setw(8)
              << cell(s.successPercent, 1, "%") << "  " << std::setw(10) << cell(s.medianTime, 4) << "  "
              << std::setw(10) << cell(s.medianLength, 3) << "  " << std::setw(10) << cell(s.medianExpansions, 0)
              << "  " << std::setw(7) << cell(s.validPercent, 1, "%") << "\n";
        o << "(medians; time over all runs, length over exact solutions; valid = exact solutions passing the "
             "independent re-check: FCL at <= 2 mm of wheel travel for se2, the exact cell walk for 2D)\n";
        return o.str();
    }

    std::vector<FocalBoundRow> focalBounds(const BenchmarkConfig &cfg, double bound)
    {
        std::vector<FocalBoundRow> rows;
        for (const auto &pc : cfg.problems)
            for (auto &bp : buildProblems(pc, cfg.path))
            {
                if (!bp.world)
                    continue;  // 2D problems: no lattice
                auto astar = std::make_shared<LatticeAStar>(bp.setup->getSpaceInformation(), bp.world);
                astar->setProblemDefinition(bp.setup->getProblemDefinition());
                astar->setup();
                FocalBoundRow row;
                row.problem = pc.name;
                row.index = bp.index;
                row.bound = bound;
                const ob::PlannerStatus status = astar->solve(ob::plannerNonTerminatingCondition());
                const auto &lp = astar->getLatticePath();
                if (status == ob::PlannerStatus::EXACT_SOLUTION && !lp.empty())
                {
                    const auto &env = *bp.world->lattice;
                    const int start = env.stateId(lp.front().ix, lp.front().iy, lp.front().heading);
                    const int goal = env.stateId(lp.back().ix, lp.back().iy, lp.back().heading);
                    const search::SE2Heuristic h(env, lp.back().ix, lp.back().iy, lp.back().heading,
                                                 search::SE2Heuristic::Kind::Dijkstra2DTurn);
                    const auto b = search::focalExpansionBound(env, start, goal, h, bound);
                    row.reachable = true;
                    row.astarExpansions = astar->getExpansions();
                    row.pathStates = b.optimalPathStates;
                    row.mustExpand = b.mustExpand;
                    row.fewestActions = b.fewestActions;
                }
                rows.push_back(row);
            }
        return rows;
    }

    std::string formatFocalBounds(const std::vector<FocalBoundRow> &rows)
    {
        std::ostringstream o;
        o << std::left << std::setw(16) << "problem" << std::right << std::setw(14) << "A* expansions" << std::setw(13)
          << "path states" << std::setw(15) << "must expand" << std::setw(20) << "must / A* (median)" << std::setw(20)
          << "problems > 0.5 x A*" << "\n";
        std::vector<std::string> order;
        std::map<std::string, std::vector<const FocalBoundRow *>> byProblem;
        for (const auto &r : rows)
        {
            if (!byProblem.count(r.problem))
                order.push_back(r.problem);
            byProblem[r.problem].push_back(&r);
        }
        auto median = [](std::vector<double> v) {
            if (v.empty())
                return std::numeric_limits<double>::quiet_NaN();
            std::sort(v.begin(), v.end());
            return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
        };
        for (const auto &name : order)
        {
            std::vector<double> ex, ps, must, ratio;
            std::size_t over = 0;
            for (const auto *r : byProblem[name])
            {
                if (!r->reachable)
                    continue;
                ex.push_back(static_cast<double>(r->astarExpansions));
                ps.push_back(static_cast<double>(r->pathStates));
                const double lower = static_cast<double>(std::max(r->mustExpand, r->fewestActions));
                must.push_back(lower);
                ratio.push_back(r->astarExpansions > 0 ? lower / static_cast<double>(r->astarExpansions) : 1.0);
                over += lower > 0.5 * static_cast<double>(r->astarExpansions);
            }
            const std::string label =
                byProblem[name].size() > 1 ? name + " (" + std::to_string(byProblem[name].size()) + ")" : name;
            o << std::left << std::setw(16) << label << std::right << std::fixed << std::setprecision(0) << std::setw(14)
              << median(ex) << std::setw(13) << median(ps) << std::setw(15) << median(must) << std::setw(20)
              << std::setprecision(3) << median(ratio) << std::setw(20)
              << (std::to_string(over) + " of " + std::to_string(ex.size())) << "\n";
        }
        return o.str();
    }
}  // namespace avin::planning
