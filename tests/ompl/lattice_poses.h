#pragma once
// Test helper shared by the OMPL tests: random valid poses of a footprint lattice.
#include "avin/grid/random.h"
#include "avin/ompl/lattice_frame.h"
#include "avin/search/se2_lattice.h"

namespace avin_test
{
    /** A pose drawn uniformly from the lattice's cells and headings until one is valid. */
    inline avin::planning::LatticePose randomValidPose(const avin::search::SE2LatticeEnvironment &env,
                                                       avin::grid::Rng &rng)
    {
        for (;;)
        {
            const avin::planning::LatticePose q{static_cast<int>(rng.uniformInt(0, env.width())),
                                                static_cast<int>(rng.uniformInt(0, env.height())),
                                                static_cast<int>(rng.uniformInt(0, env.numHeadings()))};
            if (env.poseValid(q.ix, q.iy, q.heading))
                return q;
        }
    }
}  // namespace avin_test
