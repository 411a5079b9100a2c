#pragma once
// The 2D 8-connected grid world: states are cells, moves go to the eight neighbours at cost 1
// (straight) or sqrt(2) (diagonal). Costs are in cells.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "avin/grid/occupancy_grid.h"

namespace avin::search
{
    /** The eight moves, counter-clockwise from +x: action a moves by (MOVE_DX[a], MOVE_DY[a]). */
    constexpr int NUM_MOVES_2D = 8;
    constexpr std::array<int, 8> MOVE_DX = {1, 1, 0, -1, -1, -1, 0, 1};
    constexpr std::array<int, 8> MOVE_DY = {0, 1, 1, 1, 0, -1, -1, -1};
    inline double moveCost2D(int action)
    {
        return (action & 1) ? std::sqrt(2.0) : 1.0;
    }
    /** Action index of the move (dx, dy), or -1 if it is not one of the eight. */
    int moveIndex2D(int dx, int dy);

    class Grid2DEnvironment
    {
    public:
        /** @param allowCornerCutting if false (default: datasets, rollouts, MovingAI), a diagonal move
         *  needs both orthogonal neighbours free. */
        explicit Grid2DEnvironment(const grid::OccupancyGrid &grid, bool allowCornerCutting = false);

        int numStates() const
        {
            return width_ * height_;
        }
        int width() const
        {
            return width_;
        }
        int height() const
        {
            return height_;
        }
        bool allowCornerCutting() const
        {
            return allowCornerCutting_;
        }
        int stateId(int ix, int iy) const
        {
            return iy * width_ + ix;
        }
        int cellX(int s) const
        {
            return s % width_;
        }
        int cellY(int s) const
        {
            return s / width_;
        }
        bool isFree(int ix, int iy) const
        {
            return ix >= 0 && iy >= 0 && ix < width_ && iy < height_ && !blocked_[padded(ix, iy)];
        }
        /** Whether moving with @p action from free cell (ix, iy) is allowed. */
        bool moveValid(int ix, int iy, int action) const
        {
            const int p = padded(ix, iy);
            if (blocked_[p + offset_[action]])
                return false;
            if ((action & 1) && !allowCornerCutting_)
                return !blocked_[p + MOVE_DX[action]] && !blocked_[p + MOVE_DY[action] * pw_];
            return true;
        }

        template <class F>
        void forEachSuccessor(int s, F &&f) const
        {
            const int ix = s % width_, iy = s / width_;
            const int p = padded(ix, iy);
            if (blocked_[p])
                return;  // an occupied cell has no moves (e.g. a search started inside an obstacle)
            for (int a = 0; a < NUM_MOVES_2D; ++a)
            {
                if (blocked_[p + offset_[a]])
                    continue;
                if ((a & 1) && !allowCornerCutting_ && (blocked_[p + MOVE_DX[a]] || blocked_[p + MOVE_DY[a] * pw_]))
                    continue;
                f(s + MOVE_DX[a] + MOVE_DY[a] * width_, cost_[a]);
            }
        }

    private:
        int padded(int ix, int iy) const
        {
            return (iy + 1) * pw_ + (ix + 1);
        }
        int width_;
        int height_;
        int pw_;  // padded width (one blocked cell of border on every side)
        bool allowCornerCutting_;
        std::vector<std::uint8_t> blocked_;
        std::array<int, 8> offset_{};
        std::array<double, 8> cost_{};
    };

    /** Octile distance in cells: the exact cost on an empty 8-connected grid (admissible, consistent). */
    inline double octileDistance(int dx, int dy)
    {
        const int ax = dx < 0 ? -dx : dx, ay = dy < 0 ? -dy : dy;
        const int mn = ax < ay ? ax : ay, mx = ax < ay ? ay : ax;
        return (mx - mn) + std::sqrt(2.0) * mn;
    }
    inline double euclideanDistance(double dx, double dy)
    {
        return std::sqrt(dx * dx + dy * dy);
    }

    /** Octile heuristic to a goal cell for a Grid2DEnvironment. */
    struct OctileHeuristic2D
    {
        const Grid2DEnvironment *env;
        int goalX, goalY;
        double operator()(int s) const
        {
            return octileDistance(env->cellX(s) - goalX, env->cellY(s) - goalY);
        }
    };

    /** Exact cost-to-go (cells) from every cell to @p goal on the 8-connected grid (Dijkstra; moves are
     *  symmetric so a forward search from the goal gives the backward field). Unreachable: infinity. */
    std::vector<double> costToGoField2D(const Grid2DEnvironment &env, int goalX, int goalY);
}  // namespace avin::search
