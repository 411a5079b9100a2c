#include "avin/search/grid2d.h"

#include "avin/search/astar.h"

namespace avin::search
{
    int moveIndex2D(int dx, int dy)
    {
        for (int a = 0; a < NUM_MOVES_2D; ++a)
            if (MOVE_DX[a] == dx && MOVE_DY[a] == dy)
                return a;
        return -1;
    }

    Grid2DEnvironment::Grid2DEnvironment(const grid::OccupancyGrid &grid, bool allowCornerCutting)
      : width_(grid.width()), height_(grid.height()), pw_(grid.width() + 2), allowCornerCutting_(allowCornerCutting)
    {
        blocked_.assign(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(height_ + 2), 1);
        for (int iy = 0; iy < height_; ++iy)
            for (int ix = 0; ix < width_; ++ix)
                blocked_[padded(ix, iy)] = grid.occupied(ix, iy) ? 1 : 0;
        for (int a = 0; a < NUM_MOVES_2D; ++a)
        {
            offset_[a] = MOVE_DX[a] + MOVE_DY[a] * pw_;
            cost_[a] = moveCost2D(a);
        }
    }

    std::vector<double> costToGoField2D(const Grid2DEnvironment &env, int goalX, int goalY)
    {
        if (!env.isFree(goalX, goalY))
            return std::vector<double>(static_cast<std::size_t>(env.numStates()), INFINITE_COST);
        AStar<Grid2DEnvironment> search(env);
        search.dijkstra(env.stateId(goalX, goalY));
        return search.costField();
    }
}  // namespace avin::search
