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
// are rasterised once per heading into cell offsets; SE2LatticeEnvironment evaluates them for every
// state at construction, so a search does no collision checks.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "avin/grid/footprint.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/search/cost_to_go_2d.h"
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
     *  the lattice speaks cells and heading indices.
     *
     *  Construction precomputes, for every state, which of the 10 motions are valid (and whether the
     *  pose itself is), with word-parallel ANDs of shifted copies of a bit-packed free map: 2 bytes per
     *  state (BYTES_PER_STATE; 2 MiB at 256 x 256 x 16, 2 GiB at the 2^30-state cap). forEachSuccessor
     *  then iterates the set bits of one 16-bit word; it does no collision checks at search time.
     *  Immutable after construction (the one lazily built member, the relaxed 2D space, is built under
     *  std::call_once), so one environment can serve concurrent searches. */
    /** Memory one lattice state costs in a planning query: its validity word and the g-value, parent
     *  and stamp arrays of one search over it (rounded up). */
    constexpr std::uint64_t PLANNING_BYTES_PER_LATTICE_STATE = 24;
    /** The default bound on a lattice's planning memory (checkLatticeMemory): 4 GiB. */
    constexpr std::uint64_t DEFAULT_LATTICE_MEMORY_LIMIT = std::uint64_t(4) << 30;

    /** Throws avin::InputError naming the size when a width x height x headings lattice would need
     *  more than @p limitBytes to plan on (PLANNING_BYTES_PER_LATTICE_STATE per state), before any of
     *  it is built: an absurd map is one clear error, not std::bad_alloc gigabytes later. */
    void checkLatticeMemory(double width, double height, int numHeadings, double resolution,
                            std::uint64_t limitBytes = DEFAULT_LATTICE_MEMORY_LIMIT);

    class SE2LatticeEnvironment
    {
    public:
        /** Bytes per lattice state held by the environment (the validity word). */
        static constexpr std::size_t BYTES_PER_STATE = 2;

        /** @throws avin::InputError when the lattice needs more than @p memoryLimitBytes to plan on
         *  (checkLatticeMemory) or has more than 2^30 states. */
        SE2LatticeEnvironment(const grid::OccupancyGrid &grid, std::shared_ptr<const SE2LatticeGeometry> geometry,
                              std::uint64_t memoryLimitBytes = DEFAULT_LATTICE_MEMORY_LIMIT);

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
        /** Cell and heading of state @p s (0 <= s < numStates()) without a hardware divide. */
        void decode(int s, int &ix, int &iy, int &h) const
        {
            const auto us = static_cast<std::uint32_t>(s);
            const std::uint32_t cell = nhDiv_.div(us);
            h = static_cast<int>(us - cell * static_cast<std::uint32_t>(nh_));
            const std::uint32_t y = widthDiv_.div(cell);
            iy = static_cast<int>(y);
            ix = static_cast<int>(cell - y * static_cast<std::uint32_t>(width_));
        }
        bool inBounds(int ix, int iy) const
        {
            return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
        }
        bool poseValid(int ix, int iy, int h) const
        {
            if (!inBounds(ix, iy) || h < 0 || h >= nh_)
                return false;
            return (valid_[static_cast<std::size_t>(stateId(ix, iy, h))] & POSE_VALID_BIT) != 0;
        }
        /** Whether motion @p m from the valid pose (ix, iy, h) is collision-free and stays on the map
         *  (false from an invalid pose: every swept set contains the start pose). */
        bool motionValid(int ix, int iy, int h, int m) const
        {
            if (!inBounds(ix, iy) || h < 0 || h >= nh_ || m < 0 || m >= NUM_ACTIONS_SE2)
                return false;
            return (valid_[static_cast<std::size_t>(stateId(ix, iy, h))] >> m) & 1u;
        }
        /** The valid motions from state @p s as a bit mask (bit m: motion m), as forEachSuccessor uses it. */
        unsigned motionMask(int s) const
        {
            return valid_[static_cast<std::size_t>(s)] & MOTION_BITS;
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

        /** Calls f(next, cost) for the valid motions from @p s, in motion order 0..9. */
        template <class F>
        void forEachSuccessor(int s, F &&f) const
        {
            const unsigned v = valid_[static_cast<std::size_t>(s)];
            unsigned m = v & MOTION_BITS;
            const int *delta = stateDelta_.data() + ((v >> WRAP_SHIFT) & 3u) * NUM_ACTIONS_SE2;
            while (m != 0)
            {
                const int a = detail::lowestBit(m);
                m &= m - 1;
                f(s + delta[a], cost_[a]);
            }
        }

        /** Cells where at least one heading is a valid pose (the relaxed 2D space of the SE(2) lattice).
         *  Computed on first use, once per environment (thread-safe). */
        const grid::OccupancyGrid &anyHeadingFreeGrid() const;
        /** The 8-connected grid over anyHeadingFreeGrid() with corner cutting: the relaxation that the
         *  Dijkstra2D heuristics search. Built with it, on first use, once per environment. */
        const Grid2DEnvironment &relaxedGrid2D() const;
        /** The footprint-aware 2D relaxation, as move masks per cell (bit a: move a): the cell edges
         *  that some heading of the footprint can translate along (a valid lattice translation at that
         *  heading, in either direction). Every lattice translation is such an edge, and turns stay in
         *  their cell, so a 2D search over it (turns at cost 0) is admissible; it is never below the
         *  any-heading relaxation, whose edges it keeps only where the footprint passes. Built on first
         *  use, once per environment (thread-safe). */
        const std::vector<std::uint8_t> &footprintMoveMasks() const;

    private:
        // valid_ word: bits 0..9 motion m valid; bits 10..11 which row of stateDelta_ (0: heading
        // 1..nh-2, 1: heading 0, 2: heading nh-1, where a turn wraps); bit 15 the pose is valid.
        static constexpr unsigned MOTION_BITS = (1u << NUM_ACTIONS_SE2) - 1u;
        static constexpr unsigned WRAP_SHIFT = 10;
        static constexpr unsigned POSE_VALID_BIT = 1u << 15;
        void computeValidity(const grid::OccupancyGrid &grid);

        std::shared_ptr<const SE2LatticeGeometry> geom_;
        int width_;
        int height_;
        int nh_;
        detail::FastDivU32 nhDiv_;
        detail::FastDivU32 widthDiv_;
        std::vector<std::uint16_t> valid_;                         // per state, see above
        std::array<int, 3 * NUM_ACTIONS_SE2> stateDelta_{};         // state id difference per motion
        std::array<double, NUM_ACTIONS_SE2> cost_{};
        struct AnyHeadingCache
        {
            std::once_flag once;
            grid::OccupancyGrid grid;
            std::unique_ptr<Grid2DEnvironment> relaxed;
            std::once_flag footprintOnce;
            std::vector<std::uint8_t> footprintMasks;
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
            Dijkstra2DTurn,   ///< the 2D field + turn cost to the goal heading
            Footprint2D,      ///< 2D cost-to-go over the footprint-aware relaxation (footprintMoveMasks)
            Footprint2DTurn,  ///< that field + turn cost: the strongest classical one (>= dijkstra2d_turn)
        };
        /** How the 2D field of the Dijkstra and Footprint kinds is computed: Complete = over the whole
         *  map at construction; Lazy = as far as the states asked for need (ResumableCostToGo2D, focused
         *  on a start cell), so a query pays for what its search touches. Same values either way. */
        enum class Evaluation
        {
            Complete,
            Lazy,
        };
        /** Builds the heuristic for a goal pose. The field kinds search their 2D graph backwards from
         *  the goal (ResumableCostToGo2D), polling @p stop (a planner's termination condition): when it
         *  fires, stopped() is true and the heuristic is 0 where the field was not yet searched
         *  (admissible, but the caller should give up). */
        /** @p evaluation Lazy: the field is searched on demand, towards @p focusState's cell (a lattice
         *  state, normally the query's start; -1: none); stop is then polled as the field grows. */
        SE2Heuristic(const SE2LatticeEnvironment &env, int goalX, int goalY, int goalHeading, Kind kind,
                     const std::function<bool()> &stop = {}, Evaluation evaluation = Evaluation::Complete,
                     int focusState = -1);
        SE2Heuristic(const SE2LatticeEnvironment &&, int, int, int, Kind, const std::function<bool()> & = {},
                     Evaluation = Evaluation::Complete, int = -1) = delete;

        /** True when @p stop ended the 2D search before the field was complete (the unsearched cells
         *  then read 0). */
        bool stopped() const
        {
            return costToGo_ && costToGo_->stopped();
        }
        /** Whether the kind has a 2D field (Dijkstra2D*, Footprint2D*). */
        static bool hasField(Kind k)
        {
            return k == Kind::Dijkstra2D || k == Kind::Dijkstra2DTurn || k == Kind::Footprint2D ||
                   k == Kind::Footprint2DTurn;
        }
        /** Cells of the 2D field searched so far (0 for the closed-form kinds). */
        std::size_t fieldExpansions() const
        {
            return costToGo_ ? costToGo_->expansions() : 0;
        }

        double operator()(int s) const
        {
            // The state is decoded by multiplications (FastDivU32), and the turn term comes from a
            // per-heading table built with the same expression: the values are those of
            // octileDistance(...) + turnCost * headingDistance(h, goalHeading), bit for bit.
            const auto us = static_cast<std::uint32_t>(s);
            const std::uint32_t cell = nhDiv_.div(us);
            const auto h = us - cell * nh_;
            switch (kind_)
            {
                case Kind::Zero:
                    return 0.0;
                case Kind::Octile:
                case Kind::OctileTurn:
                {
                    const std::uint32_t y = widthDiv_.div(cell);
                    const int x = static_cast<int>(cell - y * width_);
                    const double d = octileDistance(x - goalX_, static_cast<int>(y) - goalY_);
                    return kind_ == Kind::Octile ? d : d + turn_[h];
                }
                case Kind::Dijkstra2D:
                case Kind::Footprint2D:
                    return costToGo_->at(static_cast<int>(cell));
                case Kind::Dijkstra2DTurn:
                case Kind::Footprint2DTurn:
                    return costToGo_->at(static_cast<int>(cell)) + turn_[h];
            }
            return 0.0;
        }
        Kind kind() const
        {
            return kind_;
        }
        /** The whole 2D field (empty for the closed-form kinds); a Lazy heuristic completes it first. */
        const std::vector<double> &field() const;
        static const char *name(Kind k);
        /** Every kind's name, comma-separated (as OMPL's parameter range strings want them). */
        static const char *names();
        /** Parses one of names(); throws avin::InputError. */
        static Kind parse(const std::string &name);

    private:
        int goalX_, goalY_, goalH_;
        Kind kind_;
        double turnCost_;
        std::uint32_t nh_;
        std::uint32_t width_;
        detail::FastDivU32 nhDiv_;
        detail::FastDivU32 widthDiv_;
        std::vector<double> turn_;  ///< per heading: turnCost * headingDistance(h, goalHeading)
        std::unique_ptr<ResumableCostToGo2D> costToGo_;  ///< the 2D field of the field kinds
        static const std::vector<double> EMPTY_FIELD;
    };
}  // namespace avin::search
