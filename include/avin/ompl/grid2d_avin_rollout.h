#pragma once
// Grid2DAVINRollout: a 2D planning network (AVIN-2D, VIN, HVIN) rolled out on the 2D grid world, as
// an OMPL planner. Torch-free header (the network sits behind avin::learning::Model).
#include <memory>

#include "avin/ompl/grid2d_astar.h"
#include "avin/ompl/rollout_planner.h"

namespace avin::planning
{
    /**
       @anchor gGrid2DAVINRollout
       @par Short description
       The paper's 2D experiments through OMPL: from the start cell, every step builds the
       robot-centred window of the grid (cells outside the map are obstacles; the goal map holds 1
       at the goal cell), runs the network once (batch 1) and moves to the neighbour its action
       names (search::MOVE_DX / MOVE_DY). A move into an obstacle or off the map is not applied: the
       rollout stops with an approximate solution. Diagonal moves follow the problem's rule: they
       may cut a corner only when its GridMotionValidator allows corner cutting, so every returned
       path is valid there. A model whose card (dataset.corner_cutting) names the other rule is
       used all the same, with a warning: it was trained on another world.

       A goal outside the S x S window is replaced by a subgoal: the window cell with the least
       obstacle-aware 2D cost-to-go to the goal cell (one Dijkstra per query, recomputed per step;
       parameter `subgoals`, off = an empty goal map as data::rollout shows).

       The rollout stops at the goal cell (the exact goal state is then joined as in Grid2DAStar), or
       with an approximate solution ending at the visited cell nearest to the goal state after
       `max_steps` actions (0 = 4 x (map width + height)), an invalid move, a revisited cell (the
       window depends only on the cell, so a deterministic policy would cycle forever), or when the
       termination condition (polled after every network call) is true.

       The problem, anchors, joins, goal types, solution path and planner data are Grid2DAStar's;
       its `weight` parameter does not apply and `corner_cutting` follows the motion validator, so
       neither is declared
       (expansions = network calls, search time = rollout time).

       Parameters: model (an AVIN-2D, VIN or HVIN model file, loaded at setup(); an AVIN-SE2 model
       makes setup() fail and solve() return CRASH), max_steps, subgoals, inference_threads
       (LibTorch intra-op threads, process-wide, set at each solve(); default 1). Progress: steps,
       network calls, inference time.

       @par External documentation
       D. Schleich, T. Klamt, S. Behnke, Value Iteration Networks on Multiple Levels of Abstraction,
       RSS 2019. A. Tamar, Y. Wu, G. Thomas, S. Levine, P. Abbeel, Value Iteration Networks, NIPS 2016.
    */
    /** \brief A 2D planning network rolled out on the 8-connected grid world */
    class Grid2DAVINRollout : public RolloutPlanner<Grid2DAStar>
    {
    public:
        /** \brief Constructor; @p grid may be null (then taken from the validity checker in setup()). */
        explicit Grid2DAVINRollout(const ompl::base::SpaceInformationPtr &si, GridPtr grid = nullptr);
        ~Grid2DAVINRollout() override;

        /** \brief Grid2DAStar's setup, then loads and checks the model (never throws: errors make
            solve() return CRASH). */
        void setup() override;

    protected:
        /** \brief The rollout in place of Grid2DAStar's search (anchors, goal joins and the path
            come from Grid2DAStar::solveImpl). */
        GridOutcome searchGrid(const GridQuery &query) override;
        void beginQuery() override;
    };

    /** \brief Shared pointer to a Grid2DAVINRollout. */
    using Grid2DAVINRolloutPtr = std::shared_ptr<Grid2DAVINRollout>;
}  // namespace avin::planning
