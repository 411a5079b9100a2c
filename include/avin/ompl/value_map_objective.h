#pragma once
// ValueMapObjective: path length, with the AVIN value map as the cost-to-go heuristic of stock
// OMPL planners (BIT*, RRT*, ...). Torch-free header.
#include <memory>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>

#include "avin/ompl/footprint_world.h"
#include "avin/ompl/lattice_frame.h"

namespace avin::learning
{
    class Model;
    class ValueCalibration;
    class ValueMap;
}  // namespace avin::learning

namespace avin::planning
{
    /** \brief The AVIN value map of one lattice query: the network sees the lattice's any-heading-free
        cells (where some heading of the footprint is valid) as its 2D map. Runs the network
        @p networkCalls times (one batch). Throws avin::QueryError for blocked start/goal cells. */
    std::shared_ptr<const learning::ValueMap> latticeValueMap(const learning::Model &model,
                                                              const learning::ValueCalibration &calibration,
                                                              const FootprintWorld &world, const LatticePose &start,
                                                              const LatticePose &goal, int networkCalls = 1);

    /**
       Path length in metres (as PathLengthOptimizationObjective: the SE(2) distance with the SO(2)
       weight of FootprintProblem, i.e. the lattice cost), whose heuristics come from an AVIN value map:
       - costToGo(s) (set as the cost-to-go heuristic) and motionCostHeuristic(s, goal) — the form
         BIT* uses for its cost-to-go — return the value map's estimate at s's cell, in metres, plus
         the turn to the goal heading (wheel radius x |yaw difference|);
       - motionCostHeuristic(a, b) for any other pair stays the admissible SE(2) distance (BIT*'s
         cost-to-come and edge heuristics).
       Cells outside the map or unreachable in 2D fall back to the admissible distance to the goal.
       The estimate is NOT admissible: with BIT* turn pruning off (`setPruning(false)`), since pruning
       with an inadmissible heuristic can discard the optimal solution's states; the solution cost is
       unaffected (the true path length is what is optimised and reported).
    */
    class ValueMapObjective : public ompl::base::PathLengthOptimizationObjective
    {
    public:
        /** @p goal: the goal state of the query (copied). */
        ValueMapObjective(const ompl::base::SpaceInformationPtr &si, std::shared_ptr<const FootprintWorld> world,
                          std::shared_ptr<const learning::ValueMap> valueMap, const ompl::base::State *goal);
        ~ValueMapObjective() override;

        ompl::base::Cost motionCostHeuristic(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        /** \brief The value-map estimate from @p state to the goal [m]. */
        double estimate(const ompl::base::State *state) const;

    private:
        std::shared_ptr<const FootprintWorld> world_;
        std::shared_ptr<const learning::ValueMap> valueMap_;
        ompl::base::State *goal_;
        double goalYaw_{0.0};
    };
}  // namespace avin::planning
