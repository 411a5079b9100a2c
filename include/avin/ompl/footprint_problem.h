#pragma once
// FootprintProblem: an OMPL SE(2) problem for a wheeled footprint on an occupancy grid.
//
//   auto problem = avin::planning::FootprintProblem(map, avin::grid::Footprint::centauro(), {0.2});
//   ompl::geometric::SimpleSetup ss(problem.spaceInformation());
//   ss.setStartAndGoalStates(problem.state(x0, y0, yaw0), problem.state(x1, y1, yaw1));
//   ss.setPlanner(std::make_shared<avin::planning::LatticeAStar>(ss.getSpaceInformation()));
//
// The state space is ompl::base::SE2StateSpace over the map's bounds. Its distance is the weighted
// sum 1.0 * |dxy| + w * |dyaw| (CompoundStateSpace::distance), and w is set to the footprint's
// wheel radius, so OMPL's path length of a lattice path equals the lattice cost in metres (a turn
// by one heading costs the arc the outermost wheel travels).
#include <memory>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include "avin/ompl/footprint_motion_validator.h"
#include "avin/ompl/footprint_validity_checker.h"
#include "avin/ompl/footprint_world.h"

namespace avin::planning
{
    /** Builds the SE2StateSpace, SpaceInformation, FCL validity checker and motion validator. */
    class FootprintProblem
    {
    public:
        /** @throws avin::InputError on bad options (see FootprintWorld::create). */
        FootprintProblem(const grid::OccupancyGrid &map, const grid::Footprint &footprint,
                         const FootprintWorldOptions &options = {});
        /** Uses an existing world (e.g. shared between several problems). */
        explicit FootprintProblem(FootprintWorldPtr world);

        /** The set-up SpaceInformation (validity checker, motion validator, resolution). */
        const ompl::base::SpaceInformationPtr &spaceInformation() const
        {
            return si_;
        }
        const std::shared_ptr<ompl::base::SE2StateSpace> &stateSpace() const
        {
            return space_;
        }
        const FootprintWorldPtr &world() const
        {
            return world_;
        }
        const LatticeFrame &frame() const
        {
            return world_->frame;
        }
        const std::shared_ptr<FootprintValidityChecker> &validityChecker() const
        {
            return checker_;
        }
        const std::shared_ptr<FootprintMotionValidator> &motionValidator() const
        {
            return validator_;
        }

        /** A state at (x, y, yaw) [m, rad]; yaw is normalised to [-pi, pi). */
        ompl::base::ScopedState<ompl::base::SE2StateSpace> state(double x, double y, double yaw) const;
        /** The state of lattice pose (ix, iy, heading). */
        ompl::base::ScopedState<ompl::base::SE2StateSpace> latticeState(int ix, int iy, int heading) const;

        /** The fraction of the space extent passed to setStateValidityCheckingResolution: small enough
         *  that both components' longest valid segment is <= sweepStep cells of wheel travel (so
         *  PathGeometric::interpolate and OMPL's own checks are as dense as the motion validator). */
        double validityCheckingResolution() const
        {
            return resolutionFraction_;
        }

    private:
        void build();

        FootprintWorldPtr world_;
        std::shared_ptr<ompl::base::SE2StateSpace> space_;
        ompl::base::SpaceInformationPtr si_;
        std::shared_ptr<FootprintValidityChecker> checker_;
        std::shared_ptr<FootprintMotionValidator> validator_;
        double resolutionFraction_{0.01};
    };
}  // namespace avin::planning
