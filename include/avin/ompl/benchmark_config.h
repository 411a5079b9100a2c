#pragma once
// The ompl_benchmark .cfg format (OMPL.app's benchmark configs), read by our own parser, plus this
// library's extensions. Semantics follow OMPL.app 1.5.2 key by key (docs/BENCHMARKING.md), except
// that unknown sections, keys, planners and malformed numbers are errors naming file and line
// (OMPL.app ignores unknown planners and keys silently).
//
//   [problem]            name, world, robot, start.{x,y,theta}, goal.{x,y,theta}, volume.{min,max}.{x,y},
//                        threshold, objective, objective.threshold, statespace, solution_length,
//                        extensions: resolution (planning cell size, m), model (AVIN model file),
//                        generate.{kind,size,count,seed} (a generated problem set), any other
//                        problem.<k> = a SpaceInformation / state-space parameter for all planners.
//   [benchmark]          time_limit, mem_limit, run_count (required), output, save_paths, simplify,
//                        extension: plugins (':'-separated shared libraries)
//   [planner]            <p>=            a new instance of planner <p>
//                        <p>.<param>=v   a parameter of the last instance of <p> (created if none)
//                        <p>.name=X      the instance's name (log: geometric_X)
//                        problem.<k>=v   a SpaceInformation parameter for the last/next instance
// A file may hold several [problem] sections: each starts a new problem (an extension).
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace avin::planning
{
    /** A value with the line it came from, for error messages. */
    struct CfgValue
    {
        std::string value;
        int line{0};
    };

    struct PoseSpec
    {
        double x{0}, y{0}, theta{0};
        bool hasTheta{false};
    };

    struct ProblemConfig
    {
        int line{0};  ///< line of the [problem] header
        std::string name;
        std::string world;  ///< resolved against the cfg's directory
        std::string robot;  ///< footprint YAML, resolved; "" = Centauro
        std::string model;  ///< AVIN model file, resolved; "" = none
        std::optional<PoseSpec> start, goal;
        std::optional<std::pair<PoseSpec, PoseSpec>> volume;  ///< min, max (x, y)
        double threshold{1e-6};
        std::string objective{"length"};
        std::optional<double> objectiveThreshold;
        std::string statespace{"se2"};  ///< se2 | realvector2 (2D grid world)
        double resolution{0.0};          ///< planning cell size [m]; 0 = default (0.2 for se2, the map's for 2D)
        bool cornerCutting{false};       ///< realvector2: diagonal motions may pass between two blocked cells
        /** generate.* : a generated problem set instead of world/start/goal. */
        struct Generate
        {
            std::string kind;  ///< grid2d | maze2d | se2 | rooms | corridors | clutter
            int size{32};
            int count{10};
            unsigned long long seed{1};
            /** rooms | corridors | clutter: only queries where lattice A* (footprint2d_turn) expands at
             *  least this many states are kept (drawn again until one does). */
            long long minExpansions{0};
        };
        std::optional<Generate> generate;
        /** Undeclared problem.<k> keys: SpaceInformation / state-space parameters for all planners. */
        std::vector<std::pair<std::string, CfgValue>> context;
    };

    struct BenchmarkSettings
    {
        double timeLimit{0};
        double memLimit{0};
        unsigned runCount{0};
        std::string output;     ///< the log path: <output dir>/<cfg stem>.log
        std::string savePaths;  ///< "" | none | all | shortest | best
        bool simplify{false};
        std::vector<std::string> plugins;
    };

    struct PlannerConfig
    {
        std::string key;   ///< registry key, e.g. rrtconnect, latticeastar
        std::string name;  ///< "" = the planner's default name
        int line{0};
        std::vector<std::pair<std::string, CfgValue>> params;   ///< declared planner parameters
        std::vector<std::pair<std::string, CfgValue>> context;  ///< problem.<k> overrides for this instance
    };

    struct BenchmarkConfig
    {
        std::string path;
        std::vector<ProblemConfig> problems;
        BenchmarkSettings benchmark;
        std::vector<PlannerConfig> planners;
    };

    /** A cfg file's text: a regular file of at most 4 MiB (avin::readInputFile); throws avin::InputError. */
    std::string readBenchmarkConfigText(const std::string &path);
    /** Whether a generate.kind names one of the large SE(2) worlds with one far query each (rooms |
     *  corridors | clutter; benchmarks/configs/hard.cfg), which alone take generate.min_expansions. */
    bool isHardWorldKind(const std::string &kind);

    /** Parses a cfg file. @p isKnownPlanner decides which [planner] keys exist (the registry);
     *  throws avin::InputError "file:line N: ..." for every malformed input. */
    BenchmarkConfig readBenchmarkConfig(const std::string &path, const std::vector<std::string> &knownPlanners);
    /** The same from text (@p sourceName in messages, @p baseDir for relative paths). */
    BenchmarkConfig parseBenchmarkConfig(const std::string &text, const std::string &sourceName,
                                         const std::string &baseDir, const std::vector<std::string> &knownPlanners);
}  // namespace avin::planning
