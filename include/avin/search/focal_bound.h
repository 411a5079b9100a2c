#pragma once
// What any bounded-suboptimal focal search must expand, whatever its focal guide.
//
// Focal search (FocalSearch, AVINGuidedSearch mode focal) returns a goal only once f_min, the least
// g + h on OPEN for the admissible anchor heuristic h, is at least C* / w. With h consistent, every
// state n with g*(n) + h(n) < C* / w has, until it is expanded with its optimal g, an ancestor on
// its optimal path on OPEN with an f below C* / w (the usual A* argument): so every such state is
// expanded before the search can end. Their number is a lower bound on the expansions of every
// focal search with bound w and anchor h, however good its guide. So is the least number of
// actions of any path from the start to the goal (a breadth-first search): every state of the path
// a search returns, but the goal, is expanded (to generate the next one). That path need not be an
// optimal one, so the length of an optimal path is no bound. When the larger of the two exceeds
// half of A*'s expansions on a problem, no guide can reach "<= 0.5 x A*'s expansions" there with
// this anchor and bound.
//
// FocalSearch admits a state to FOCAL when f <= w x f_min + FOCAL_TOLERANCE, so it may take the goal
// once f_min >= (C* - FOCAL_TOLERANCE) / w: the count uses that limit.
#include <cmath>
#include <cstddef>
#include <vector>

#include "avin/search/astar.h"
#include "avin/search/focal_search.h"

namespace avin::search
{
    struct FocalExpansionBound
    {
        double optimalCost{INFINITE_COST};  ///< C*, the least cost from start to goal (cells)
        std::size_t optimalPathStates{0};   ///< states on one optimal path, start and goal included
        std::size_t mustExpand{0};          ///< #{n : g*(n) + h(n) < (C* - FOCAL_TOLERANCE) / w}
        std::size_t fewestActions{0};       ///< the least number of actions of any start-goal path
        std::size_t reachable{0};           ///< states reachable from the start
    };

    /** An environment's graph with every successor at cost 1 (breadth-first distances by AStar). */
    template <class Env>
    struct UnitCostGraph
    {
        const Env &env;
        int numStates() const
        {
            return env.numStates();
        }
        template <class Visit>
        void forEachSuccessor(int s, Visit &&visit) const
        {
            env.forEachSuccessor(s, [&visit](int next, double) { visit(next, 1.0); });
        }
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
        {
            const UnitCostGraph<Env> unit{env};
            AStar<UnitCostGraph<Env>> bfs(unit);
            const auto r = bfs.solve(start, [goal](int s) { return s == goal; }, ZeroHeuristic{});
            out.fewestActions = static_cast<std::size_t>(std::lround(r.cost));
        }
        // Strictly below: states exactly at the limit may or may not be expanded.
        const double limit = (out.optimalCost - FOCAL_TOLERANCE) / bound;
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
