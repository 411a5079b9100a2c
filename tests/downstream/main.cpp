// Plans one 2D query through the installed library; exits 0 only if the cost is the known optimum.
#include <cmath>
#include <cstdio>

#include <avin/grid/occupancy_grid.h>
#include <avin/search/astar.h>
#include <avin/search/grid2d.h>

int main()
{
    using namespace avin;
    const auto map = grid::OccupancyGrid::fromAscii(
        ".....\n"
        ".###.\n"
        ".#...\n"
        ".#.#.\n"
        ".....\n");
    const search::Grid2DEnvironment env(map);
    search::AStar<search::Grid2DEnvironment> astar(env);
    // From the bottom-left corner (0,0) to the cell inside the hook (2,2).
    const auto r = astar.solve(env.stateId(0, 0), env.stateId(2, 2), search::OctileHeuristic2D{&env, 2, 2});
    // Optimal: (0,0)->(1,0)->(2,0)->(2,1)->(2,2), 4 straight moves (the diagonals would cut corners).
    std::printf("downstream: found=%d cost=%.6f expansions=%zu\n", r.found, r.cost, r.stats.expansions);
    return r.found && std::abs(r.cost - 4.0) < 1e-9 ? 0 : 1;
}
