#pragma once
// The SE(2) lattice of the paper's "3D locomotion" experiments.
//
// Poses: the base centre at a cell centre, heading theta_k = k * 2 pi / numHeadings (counter-clockwise
// from +x). Motions (actions): 8 translations that keep the heading (the omnidirectional moves of
// MOVE_DX/MOVE_DY, actions 0..7, 1 or sqrt(2) cells) and turns in place by -1 / +1 heading (actions 8,
// 9). Costs are in CELLS of translation: a turn costs the distance of a wheel from the base centre (in
// cells) times the turn angle (for Centauro at 0.2 m cells: sqrt(8) * pi/8 = 1.1107 cells). Multiply by
// the resolution for metres.
//
// A pose is valid when every cell under a wheel box is free; a motion is valid when the footprint is
// free at every intermediate pose sampled at <= sweepStep cells of wheel travel (default 1/4). Both
// are rasterised once per heading into cell offsets, so a check is a few array lookups.
#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "avin/grid/footprint.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/search/grid2d.h"

namespace avin::search
{
    struct LatticeMotion
    {
        int dx{0};
        int dy{0};
        int dHeading{0};
        double cost{0.0};  ///< cells
    };

    constexpr int NUM_ACTIONS_SE2 = 10;
    constexpr int ACTION_TURN_RIGHT = 8;  ///< heading - 1 (clockwise)
    constexpr int ACTION_TURN_LEFT = 9;   ///< heading + 1 (counter-clockwise)

    /** Map-independent tables of the lattice for one footprint and resolution. Immutable, shareable. */
    class SE2LatticeGeometry
    {
    public:
        SE2LatticeGeometry(const grid::Footprint &footprint, double resolution, int numHeadings = 16,
                           double sweepStep = 0.25);

        int numHeadings() const
        {
            return numHeadings_;
        }
        double resolution() const
        {
            return resolution_;
        }
        double headingAngle(int h) const;
        /** Heading index nearest to an angle (any real angle). */
        int nearestHeading(double theta) const;
        /** Cost of a turn by one heading, in cells. */
        double turnCost() const
        {
            return turnCost_;
        }
        /** Minimal number of one-step turns between two headings. */
        int headingDistance(int a, int b) const
        {
            int d = (a - b) % numHeadings_;
            if (d < 0)
                d += numHeadings_;
            return d <= numHeadings_ - d ? d : numHeadings_ - d;
        }
        const std::array<LatticeMotion, NUM_ACTIONS_SE2> &motions() const
        {
            return motions_;
        }
        /** Cells under the footprint at heading h, relative to the base cell. */
        const std::vector<grid::CellOffset> &poseCells(int h) const
        {
            return poseCells_[h];
        }
        /** Cells under the footprint along motion m from heading h (all samples, both end poses included). */
        const std::vector<grid::CellOffset> &sweptCells(int h, int m) const
        {
            return swept_[h * NUM_ACTIONS_SE2 + m];
        }
        /** Largest |dx| or |dy| of any offset: how far a check reaches beyond the base cell. */
        int reachCells() const
        {
            return reach_;
        }
        const grid::Footprint &footprint() const
        {
            return footprint_;
        }

    private:
        grid::Footprint footprint_;
        double resolution_;
        int numHeadings_;
        double turnCost_;
        int reach_{0};
        std::array<LatticeMotion, NUM_ACTIONS_SE2> motions_{};
        std::vector<std::vector<grid::CellOffset>> poseCells_;
        std::vector<std::vector<grid::CellOffset>> swept_;
    };

    /** The lattice over one map. State id = ((iy * width + ix) * numHeadings + h).
     *  The map must be at the geometry's resolution (or unitless, resolution 1); its origin is ignored:
     *  the lattice speaks cells and heading indices. */
    class SE2LatticeEnvironment
    {
    public:
        SE2LatticeEnvironment(const grid::OccupancyGrid &grid, std::shared_ptr<const SE2LatticeGeometry> geometry);

        int numStates() const
        {
            return width_ * height_ * nh_;
        }
        int width() const
        {
            return width_;
        }
        int height() const
        {
            return height_;
        }
        int numHeadings() const
        {
            return nh_;
        }
        const SE2LatticeGeometry &geometry() const
        {
            return *geom_;
        }
        std::shared_ptr<const SE2LatticeGeometry> geometryPtr() const
        {
            return geom_;
        }
        int stateId(int ix, int iy, int h) const
        {
            return (iy * width_ + ix) * nh_ + h;
        }
        int cellX(int s) const
        {
            return (s / nh_) % width_;
        }
        int cellY(int s) const
        {
            return (s / nh_) / width_;
        }
        int heading(int s) const
        {
            return s % nh_;
        }
        bool inBounds(int ix, int iy) const
        {
            return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
        }
        bool poseValid(int ix, int iy, int h) const
        {
            if (!inBounds(ix, iy) || h < 0 || h >= nh_)
                return false;
            return cellsFree(padded(ix, iy), poseStart_[h], poseStart_[h + 1]);
        }
        /** Whether motion @p m from the valid pose (ix, iy, h) is collision-free and stays on the map. */
        bool motionValid(int ix, int iy, int h, int m) const
        {
            const auto &mo = geom_->motions()[m];
            if (!inBounds(ix + mo.dx, iy + mo.dy))
                return false;
            const int k = h * NUM_ACTIONS_SE2 + m;
            return cellsFree(padded(ix, iy), sweptStart_[k], sweptStart_[k + 1]);
        }
        /** Target state of motion m from state s (no validity check). */
        int apply(int s, int m) const
        {
            const auto &mo = geom_->motions()[m];
            const int h = s % nh_;
            if (mo.dHeading != 0)
                return s - h + ((h + mo.dHeading + nh_) % nh_);
            return s + (mo.dy * width_ + mo.dx) * nh_;
        }

        template <class F>
        void forEachSuccessor(int s, F &&f) const
        {
            const int h = s % nh_;
            const int cell = s / nh_;
            const int ix = cell % width_, iy = cell / width_;
            const int p = padded(ix, iy);
            const auto &motions = geom_->motions();
            const int base = h * NUM_ACTIONS_SE2;
            for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
            {
                const auto &mo = motions[m];
                const int nx = ix + mo.dx, ny = iy + mo.dy;
                if (static_cast<unsigned>(nx) >= static_cast<unsigned>(width_) ||
                    static_cast<unsigned>(ny) >= static_cast<unsigned>(height_))
                    continue;
                if (!cellsFree(p, sweptStart_[base + m], sweptStart_[base + m + 1]))
                    continue;
                const int next = mo.dHeading != 0 ? s - h + ((h + mo.dHeading + nh_) % nh_)
                                                  : s + (mo.dy * width_ + mo.dx) * nh_;
                f(next, mo.cost);
            }
        }

        /** Cells where at least one heading is a valid pose (the relaxed 2D space of the SE(2) lattice).
         *  Computed on first use, once per environment. */
        const grid::OccupancyGrid &anyHeadingFreeGrid() const;

    private:
        grid::OccupancyGrid computeAnyHeadingFreeGrid() const;
        int padded(int ix, int iy) const
        {
            return (iy + margin_) * pw_ + (ix + margin_);
        }
        bool cellsFree(int p, int begin, int end) const
        {
            const std::uint8_t *b = blocked_.data() + p;
            for (int i = begin; i < end; ++i)
                if (b[offsets_[i]])
                    return false;
            return true;
        }

        std::shared_ptr<const SE2LatticeGeometry> geom_;
        int width_;
        int height_;
        int nh_;
        int margin_;
        int pw_;
        std::vector<std::uint8_t> blocked_;  // padded map, 1 = occupied or outside
        std::vector<int> offsets_;           // linear offsets into blocked_, all tables concatenated
        std::vector<int> poseStart_;         // [nh + 1] ranges into offsets_
        std::vector<int> sweptStart_;        // [nh * NUM_ACTIONS_SE2 + 1]
        struct AnyHeadingCache
        {
            std::once_flag once;
            grid::OccupancyGrid grid;
        };
        std::shared_ptr<AnyHeadingCache> anyHeadingCache_{std::make_shared<AnyHeadingCache>()};
    };

    /** Admissible, consistent heuristics for the SE(2) lattice (all in cells). */
    class SE2Heuristic
    {
    public:
        enum class Kind
        {
            Zero,             ///< Dijkstra
            Octile,           ///< octile distance of the base cells
            OctileTurn,       ///< octile + turn cost to the goal heading
            Dijkstra2D,       ///< obstacle-aware 2D cost-to-go over any-heading-free cells
            Dijkstra2DTurn,   ///< max(...) of the above: 2D field + turn cost (the strongest classical one)
        };
        /** Builds the heuristic for a goal pose; the Dijkstra kinds run one 2D Dijkstra over the map. */
        SE2Heuristic(const SE2LatticeEnvironment &env, int goalX, int goalY, int goalHeading, Kind kind);
        SE2Heuristic(const SE2LatticeEnvironment &&, int, int, int, Kind) = delete;  // would dangle

        double operator()(int s) const
        {
            const int h = env_->heading(s);
            const int cell = s / env_->numHeadings();
            const double turn = turnCost_ * env_->geometry().headingDistance(h, goalH_);
            switch (kind_)
            {
                case Kind::Zero:
                    return 0.0;
                case Kind::Octile:
                    return octileDistance(cell % env_->width() - goalX_, cell / env_->width() - goalY_);
                case Kind::OctileTurn:
                    return octileDistance(cell % env_->width() - goalX_, cell / env_->width() - goalY_) + turn;
                case Kind::Dijkstra2D:
                    return field_[cell];
                case Kind::Dijkstra2DTurn:
                    return field_[cell] + turn;
            }
            return 0.0;
        }
        Kind kind() const
        {
            return kind_;
        }
        /** The 2D field (empty for the non-Dijkstra kinds). */
        const std::vector<double> &field() const
        {
            return field_;
        }
        static const char *name(Kind k);
        /** Parses octile | octile_turn | dijkstra2d | dijkstra2d_turn | zero; throws avin::InputError. */
        static Kind parse(const std::string &name);

    private:
        const SE2LatticeEnvironment *env_;
        int goalX_, goalY_, goalH_;
        Kind kind_;
        double turnCost_;
        std::vector<double> field_;
    };
}  // namespace avin::search
