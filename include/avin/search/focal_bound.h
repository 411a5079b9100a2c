#pragma once
// What any bounded-suboptimal focal search must expand, whatever its focal guide.
//
// Focal search (FocalSearch, AVINGuidedSearch mode focal) returns a goal only once f_min, the least
// g + h on OPEN for the admissible anchor heuristic h, is at least C* / w. With h consistent, every
// state n with g*(n) + h(n) < C* / w has, until it is expanded with its optimal g, an ancestor on
// its optimal path on OPEN with an f below C* / w (the usual A* argument): so every such state is
// expanded before the search can end. Their number is a lower bound on the expansions of every
// focal search with bound w and anchor h, however good its guide, and so is the number of states on
// the returned path minus one (each is expanded to generate the next). When that bound exceeds half
// of A*'s expansions, no guide can reach "<= 0.5 x A*'s expansions" with this anchor and bound.
#include <cstddef>
#include <vector>

#include "avin/search/astar.h"

namespace avin::search
{
    struct FocalExpansionBound
    {
        double optimalCost{INFINITE_COST};  ///< C*, the least cost from start to goal (cells)
        std::size_t optimalPathStates{0};   ///< states on one optimal path, start and goal included
        std::size_t mustExpand{0};          ///< #{n : g*(n) + h(n) < C* / w}
        std::size_t reachable{0};           ///< states reachable from the start
    };

    /** Exact, by a full Dijkstra from @p start (g* of every reachable state), then counting. @p h must
     *  be the focal search's (consistent) anchor heuristic, in the environment's cost units. */
    template <class Env, class Heuristic>
    FocalExpansionBound focalExpansionBound(const Env &env, int start, int goal, Heuristic &&h, double bound)
    {
        FocalExpansionBound out;
        AStar<Env> dijkstra(env);
        const auto never = [](int) { return false; };
        dijkstra.solve(start, never, ZeroHeuristic{});
        out.optimalCost = dijkstra.cost(goal);
        if (out.optimalCost == INFINITE_COST)
            return out;
        out.optimalPathStates = dijkstra.pathTo(goal).size();
        // The strict "<" with a relative margin: states exactly at C* / w may or may not be expanded.
        const double limit = out.optimalCost / bound * (1.0 - 1e-12);
        for (int s = 0; s < env.numStates(); ++s)
        {
            const double g = dijkstra.cost(s);
            if (g == INFINITE_COST)
                continue;
            ++out.reachable;
            if (g + h(s) < limit)
                ++out.mustExpand;
        }
        return out;
    }
}  // namespace avin::search
