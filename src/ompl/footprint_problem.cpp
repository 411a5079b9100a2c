#include "avin/ompl/footprint_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ompl/base/spaces/RealVectorBounds.h>

#include "avin/grid/error.h"

namespace avin::planning
{
    FootprintProblem::FootprintProblem(const grid::OccupancyGrid &map, const grid::Footprint &footprint,
                                       const FootprintWorldOptions &options)
      : world_(FootprintWorld::create(map, footprint, options))
    {
        build();
    }

    FootprintProblem::FootprintProblem(FootprintWorldPtr world) : world_(std::move(world))
    {
        if (!world_)
            throw Error("FootprintProblem: no world");
        build();
    }

    void FootprintProblem::build()
    {
        const LatticeFrame &f = world_->frame;
        const double r = world_->wheelRadius();
        space_ = std::make_shared<ompl::base::SE2StateSpace>();
        ompl::base::RealVectorBounds bounds(2);
        bounds.setLow(0, f.minX());
        bounds.setHigh(0, f.maxX());
        bounds.setLow(1, f.minY());
        bounds.setHigh(1, f.maxY());
        space_->setBounds(bounds);
        // distance = 1.0 * |dxy| + r * |dyaw| (CompoundStateSpace::distance is the weighted sum): a turn
        // costs the wheel's arc, as on the lattice.
        space_->setSubspaceWeight(1, r);

        si_ = std::make_shared<ompl::base::SpaceInformation>(space_);
        checker_ = std::make_shared<FootprintValidityChecker>(si_, world_);
        si_->setStateValidityChecker(checker_);
        validator_ = std::make_shared<FootprintMotionValidator>(si_, world_);
        si_->setMotionValidator(validator_);

        // CompoundStateSpace::validSegmentCount is the max over the components, each with its longest
        // segment = fraction * its own extent (R2: the diagonal, SO2: pi). Pick the fraction that makes
        // both <= sweepStep cells of wheel travel.
        const double step = world_->sweepStep * f.resolution();
        const double diag = std::hypot(f.maxX() - f.minX(), f.maxY() - f.minY());
        double fraction = std::min(step / diag, step / (r * M_PI));
        fraction = std::clamp(fraction, 4.0 * std::numeric_limits<double>::epsilon(), 0.5);
        resolutionFraction_ = fraction;
        si_->setStateValidityCheckingResolution(fraction);
        si_->setup();
    }

    ompl::base::ScopedState<ompl::base::SE2StateSpace> FootprintProblem::state(double x, double y, double yaw) const
    {
        ompl::base::ScopedState<ompl::base::SE2StateSpace> s(space_);
        LatticeFrame::writeSE2(s.get(), x, y, yaw);
        return s;
    }

    ompl::base::ScopedState<ompl::base::SE2StateSpace> FootprintProblem::latticeState(int ix, int iy, int heading) const
    {
        ompl::base::ScopedState<ompl::base::SE2StateSpace> s(space_);
        world_->frame.toState(LatticePose{ix, iy, heading}, s.get());
        return s;
    }
}  // namespace avin::planning
