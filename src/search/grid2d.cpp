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
            stateOffset_[a] = MOVE_DX[a] + MOVE_DY[a] * width_;
            cost_[a] = moveCost2D(a);
        }
        widthDiv_ = detail::FastDivU32(static_cast<std::uint32_t>(width_));
        // The move mask of every cell: the rule of moveValid2D (target free, and for a diagonal
        // without corner cutting both orthogonal neighbours free; a test checks the two agree), none
        // from an occupied cell.
        // Branch-free: bit a = neighbour a free; a diagonal (odd a) also needs its two orthogonal
        // neighbours a - 1 and a + 1 (mod 8), which the byte rotations line up with bit a.
        moves_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
        const unsigned keepDiagonal = allowCornerCutting_ ? 0xffu : 0x55u;
        for (int iy = 0; iy < height_; ++iy)
        {
            const std::uint8_t *b = blocked_.data() + padded(0, iy);
            std::uint8_t *out = moves_.data() + static_cast<std::size_t>(stateId(0, iy));
            for (int ix = 0; ix < width_; ++ix, ++b)
            {
                unsigned fr = 0;
                for (int a = 0; a < NUM_MOVES_2D; ++a)
                    fr |= static_cast<unsigned>(b[offset_[a]] == 0) << a;
                const unsigned rotl = ((fr << 1) | (fr >> 7)) & 0xffu, rotr = ((fr >> 1) | (fr << 7)) & 0xffu;
                const unsigned m = fr & (keepDiagonal | (rotl & rotr));
                out[ix] = static_cast<std::uint8_t>(b[0] == 0 ? m : 0u);
            }
        }
    }

    std::vector<double> costToGoField2D(const Grid2DEnvironment &env, int goalX, int goalY,
                                        const std::function<bool()> &stop)
    {
        if (!env.isFree(goalX, goalY))
            return std::vector<double>(static_cast<std::size_t>(env.numStates()), INFINITE_COST);
        AStar<Grid2DEnvironment> search(env);
        SearchOptions opt;
        opt.stop = stop;
        // ~1-3 ms of Dijkstra between polls: a map below 65,536 cells never polls (its field takes
        // less than a network call), a 4000 x 4000 one polls ~250 times.
        opt.checkInterval = FIELD_CHECK_INTERVAL;
        if (search.dijkstra(env.stateId(goalX, goalY), opt).stopped)
            return {};
        std::vector<double> field;
        search.costField(field);
        return field;
    }
}  // namespace avin::search
