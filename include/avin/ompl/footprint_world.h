#pragma once
// FootprintWorld: the immutable description of one SE(2) planning problem's world, shared by the
// validity checker, the motion validator and the planners (LatticeAStar, and the AVIN planners).
#include <cstdint>
#include <memory>

#include "avin/grid/footprint.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/ompl/lattice_frame.h"
#include "avin/search/se2_lattice.h"

namespace avin::planning
{
    /** How to build a FootprintWorld from a map. */
    struct FootprintWorldOptions
    {
        /** Planning cell size [m]; 0 = the map's own. A map finer than this is resampled
         *  conservatively (OccupancyGrid::resampled); one coarser than this is an error. */
        double resolution{0.0};
        /** Lattice headings (the paper: 16). */
        int numHeadings{16};
        /** Largest wheel travel between two checked poses of a motion, in cells (lattice and
         *  motion validator alike). */
        double sweepStep{0.25};
        /** FootprintWorld::create refuses, before resampling or building anything, a lattice that
         *  needs more than this to plan on (search::checkLatticeMemory). */
        std::uint64_t memoryLimitBytes{search::DEFAULT_LATTICE_MEMORY_LIMIT};
    };

    /** Map at the planning resolution + footprint + the SE(2) lattice over them. Immutable. */
    struct FootprintWorld
    {
        grid::OccupancyGrid grid;  ///< at the planning resolution (metric frame as the input map)
        grid::Footprint footprint;
        LatticeFrame frame;
        double sweepStep{0.25};  ///< cells
        std::shared_ptr<const search::SE2LatticeGeometry> geometry;
        std::shared_ptr<const search::SE2LatticeEnvironment> lattice;

        /** Wheel radius of the footprint [m]: the SO(2) weight of the state space, the lever arm of
         *  a turn. */
        double wheelRadius() const
        {
            return footprint.wheelRadius();
        }

        /** Builds the world. @throws avin::InputError on bad options or a map coarser than the
         *  requested resolution. */
        static std::shared_ptr<const FootprintWorld> create(const grid::OccupancyGrid &map,
                                                            const grid::Footprint &footprint,
                                                            const FootprintWorldOptions &options = {});
    };

    using FootprintWorldPtr = std::shared_ptr<const FootprintWorld>;
}  // namespace avin::planning
