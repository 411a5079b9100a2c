#include "benchmark_worlds.h"

#include <algorithm>

#include "avin/grid/error.h"
#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/search/astar.h"

namespace avin::planning::detail
{
    grid::OccupancyGrid generateHardWorld(const std::string &kind, int size, std::uint64_t seed, int index)
    {
        const std::uint64_t s = grid::Rng::deriveSeed(seed, static_cast<std::uint64_t>(index));
        if (kind == "rooms")
            return grid::generateRooms(size, s);
        if (kind == "corridors")
            return grid::generateMaze(size, 7, s);  // 7-cell corridors: every heading fits, no turn in place
        if (kind == "clutter")
            return grid::generateClutter(size, s);
        throw InputError("unknown generated world kind '" + kind + "' (known: rooms, corridors, clutter)");
    }

    bool pickFarQuery(const search::SE2LatticeEnvironment &env, std::uint64_t seed, LatticePose &start,
                      LatticePose &goal, long long minExpansions)
    {
        grid::Rng rng(seed);
        auto randomPose = [&](LatticePose &p) {
            for (int k = 0; k < 10000; ++k)
            {
                p = {static_cast<int>(rng.uniformInt(0, env.width())), static_cast<int>(rng.uniformInt(0, env.height())),
                     static_cast<int>(rng.uniformInt(0, env.numHeadings()))};
                if (env.poseValid(p.ix, p.iy, p.heading))
                    return true;
            }
            return false;
        };
        const double minDistance = 0.5 * std::min(env.width(), env.height());
        search::AStar<search::SE2LatticeEnvironment> astar(env);
        for (int attempt = 0; attempt < MAX_QUERY_DRAWS; ++attempt)
        {
            if (!randomPose(start) || !randomPose(goal))
                return false;
            if (search::octileDistance(start.ix - goal.ix, start.iy - goal.iy) < minDistance)
                continue;
            const search::SE2Heuristic h(env, goal.ix, goal.iy, goal.heading, search::SE2Heuristic::Kind::Footprint2DTurn,
                                         {}, search::SE2Heuristic::Evaluation::Lazy,
                                         env.stateId(start.ix, start.iy, start.heading));
            const auto r = astar.solve(env.stateId(start.ix, start.iy, start.heading),
                                       env.stateId(goal.ix, goal.iy, goal.heading), h);
            if (r.found && static_cast<long long>(r.stats.expansions) >= minExpansions)
                return true;
        }
        return false;
    }
}  // namespace avin::planning::detail
