#include "avin/ompl/value_map_objective.h"

#include <cmath>

#include <ompl/base/SpaceInformation.h>

#include "avin/learning/value_map.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    std::shared_ptr<const learning::ValueMap> latticeValueMap(const learning::Model &model,
                                                              const learning::ValueCalibration &calibration,
                                                              const FootprintWorld &world, const LatticePose &start,
                                                              const LatticePose &goal, int networkCalls)
    {
        const auto &env = *world.lattice;
        grid::OccupancyGrid relaxed(env.width(), env.height());
        for (int y = 0; y < env.height(); ++y)
            for (int x = 0; x < env.width(); ++x)
            {
                bool any = false;
                for (int k = 0; k < env.numHeadings() && !any; ++k)
                    any = env.poseValid(x, y, k);
                relaxed.set(x, y, !any);
            }
        learning::ValueMap::Options o;
        o.maxNetworkCalls = networkCalls;
        return std::make_shared<const learning::ValueMap>(model, calibration, relaxed, data::Pose{start.ix, start.iy, 0},
                                                          data::Pose{goal.ix, goal.iy, 0}, o);
    }

    ValueMapObjective::ValueMapObjective(const ob::SpaceInformationPtr &si, std::shared_ptr<const FootprintWorld> world,
                                         std::shared_ptr<const learning::ValueMap> valueMap, const ob::State *goal)
      : ob::PathLengthOptimizationObjective(si)
      , world_(std::move(world))
      , valueMap_(std::move(valueMap))
      , goal_(si->cloneState(goal))
    {
        description_ = "Path Length (AVIN value-map heuristic)";
        double gx, gy;
        LatticeFrame::readSE2(goal_, gx, gy, goalYaw_);
        setCostToGoHeuristic([this](const ob::State *s, const ob::Goal *) { return ob::Cost(estimate(s)); });
    }

    ValueMapObjective::~ValueMapObjective()
    {
        si_->freeState(goal_);
    }

    double ValueMapObjective::estimate(const ob::State *state) const
    {
        const LatticeFrame &frame = world_->frame;
        double x, y, yaw;
        LatticeFrame::readSE2(state, x, y, yaw);
        int ix, iy;
        frame.cellOf(x, y, ix, iy);
        if (frame.inBounds(ix, iy) && ix < valueMap_->width() && iy < valueMap_->height())
        {
            const double cells = valueMap_->costToGo(ix, iy);
            if (std::isfinite(cells))
                return frame.toMetres(cells) + world_->wheelRadius() * std::abs(LatticeFrame::normalizeYaw(yaw - goalYaw_));
        }
        return si_->distance(state, goal_);
    }

    ob::Cost ValueMapObjective::motionCostHeuristic(const ob::State *s1, const ob::State *s2) const
    {
        if (si_->equalStates(s2, goal_))
            return ob::Cost(estimate(s1));
        return ob::PathLengthOptimizationObjective::motionCostHeuristic(s1, s2);
    }
}  // namespace avin::planning
