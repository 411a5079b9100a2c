#pragma once
// The 2D 8-connected grid world: states are cells, moves go to the eight neighbours at cost 1
// (straight) or sqrt(2) (diagonal). Costs are in cells.
//
// The valid moves of every cell are precomputed at construction into one byte per cell (bit a: move
// a is valid), so forEachSuccessor iterates set bits instead of testing neighbours. Memory: the padded
// occupancy bytes plus 1 byte per cell. Immutable (and so thread-safe) after construction.
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "avin/grid/occupancy_grid.h"

namespace avin::search
{
    namespace detail
    {
        /** Unsigned 32-bit division by a run-time constant without a hardware divide (Lemire, Kaser,
         *  Kurz 2019, "Faster remainder by direct computation"): with M = ceil(2^64 / d), n / d equals
         *  the high 64 bits of M * n for every 32-bit n and 2 <= d < 2^32; d = 1 is special-cased. */
        class FastDivU32
        {
        public:
            FastDivU32() = default;
            explicit FastDivU32(std::uint32_t d) : d_(d), m_(d > 1 ? ~std::uint64_t{0} / d + 1 : 0)
            {
            }
            std::uint32_t div(std::uint32_t n) const
            {
                return d_ > 1 ? static_cast<std::uint32_t>(mulHi(m_, n)) : n;
            }
            std::uint32_t divisor() const
            {
                return d_;
            }

        private:
            static std::uint64_t mulHi(std::uint64_t a, std::uint64_t b)
            {
#if defined(__SIZEOF_INT128__)
                __extension__ typedef unsigned __int128 U128;
                return static_cast<std::uint64_t>((static_cast<U128>(a) * b) >> 64);
#else
                const std::uint64_t aLo = a & 0xffffffffu, aHi = a >> 32, bLo = b & 0xffffffffu, bHi = b >> 32;
                const std::uint64_t lo = aLo * bLo, mid1 = aHi * bLo, mid2 = aLo * bHi;
                const std::uint64_t carry = ((lo >> 32) + (mid1 & 0xffffffffu) + (mid2 & 0xffffffffu)) >> 32;
                return aHi * bHi + (mid1 >> 32) + (mid2 >> 32) + carry;
#endif
            }
            std::uint32_t d_{1};
            std::uint64_t m_{0};
        };

        /** Index of the lowest set bit of a non-zero mask. */
        inline int lowestBit(unsigned mask)
        {
#if defined(__GNUC__) || defined(__clang__)
            return __builtin_ctz(mask);
#else
            int i = 0;
            while (!(mask & 1u))
            {
                mask >>= 1;
                ++i;
            }
            return i;
#endif
        }
    }  // namespace detail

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

    /** The 2D move rule, defined once for every layer (search, rollouts, datasets): moving with
     *  @p action from cell (ix, iy) is valid when the target cell is not blocked and, for a diagonal
     *  without corner cutting, neither of the two orthogonal neighbours it passes is blocked.
     *  @p blocked(x, y) says whether a cell is blocked; cells outside the map must count as blocked. */
    template <class Blocked>
    bool moveValid2D(const Blocked &blocked, int ix, int iy, int action, bool allowCornerCutting)
    {
        const int nx = ix + MOVE_DX[action], ny = iy + MOVE_DY[action];
        if (blocked(nx, ny))
            return false;
        if ((action & 1) && !allowCornerCutting)
            return !blocked(nx, iy) && !blocked(ix, ny);
        return true;
    }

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
        /** Both cell coordinates of state @p s (0 <= s < numStates()) without a hardware divide. */
        void cellXY(int s, int &ix, int &iy) const
        {
            const auto us = static_cast<std::uint32_t>(s);
            const std::uint32_t y = widthDiv_.div(us);
            iy = static_cast<int>(y);
            ix = static_cast<int>(us - y * static_cast<std::uint32_t>(width_));
        }
        /** Valid moves from state @p s as a bit mask (bit a: action a); 0 for an occupied cell. */
        unsigned moveMask(int s) const
        {
            return moves_[static_cast<std::size_t>(s)];
        }
        /** The move masks of all states (numStates() bytes, moveMask order): symmetric, as
         *  ResumableCostToGo2D needs them. */
        const std::uint8_t *moveMaskData() const
        {
            return moves_.data();
        }
        bool isFree(int ix, int iy) const
        {
            return ix >= 0 && iy >= 0 && ix < width_ && iy < height_ && !blocked_[padded(ix, iy)];
        }
        /** Whether moving with @p action from free cell (ix, iy) is allowed (moveValid2D). */
        bool moveValid(int ix, int iy, int action) const
        {
            return moveValid2D([this](int x, int y) { return blocked_[padded(x, y)] != 0; }, ix, iy, action,
                               allowCornerCutting_);
        }

        /** Calls f(next, cost) for the valid moves from @p s in action order 0..7. An occupied cell has
         *  no moves (e.g. a search started inside an obstacle). */
        template <class F>
        void forEachSuccessor(int s, F &&f) const
        {
            unsigned m = moves_[static_cast<std::size_t>(s)];
            while (m != 0)
            {
                const int a = detail::lowestBit(m);
                m &= m - 1;
                f(s + stateOffset_[a], cost_[a]);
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
        std::vector<std::uint8_t> blocked_;  // padded, 1 = occupied or outside
        std::vector<std::uint8_t> moves_;    // per state: bit a = move a valid
        std::array<int, 8> offset_{};        // into blocked_
        std::array<int, 8> stateOffset_{};   // state id difference of each move
        std::array<double, 8> cost_{};
        detail::FastDivU32 widthDiv_;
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
            int x, y;
            env->cellXY(s, x, y);
            return octileDistance(x - goalX, y - goalY);
        }
    };

    /** Exact cost-to-go (cells) from every cell to @p goal on the 8-connected grid (Dijkstra; moves are
     *  symmetric so a forward search from the goal gives the backward field). Unreachable: infinity.
     *  With @p stop (a planner's termination condition), the search polls it every
     *  FIELD_CHECK_INTERVAL expansions and returns an empty field when it fires. */
    /** Expansions of costToGoField2D between two polls of its stop callback. */
    constexpr std::size_t FIELD_CHECK_INTERVAL = std::size_t(1) << 16;

    std::vector<double> costToGoField2D(const Grid2DEnvironment &env, int goalX, int goalY,
                                        const std::function<bool()> &stop = {});
}  // namespace avin::search
