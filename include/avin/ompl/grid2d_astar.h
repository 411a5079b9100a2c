#pragma once
// Grid2DAStar: 8-connected A* on the 2D grid world, as an OMPL planner.
#include <functional>
#include <memory>
#include <vector>

#include "avin/ompl/discrete_search_planner.h"
#include "avin/ompl/grid2d_problem.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"

namespace avin::planning
{
    /**
       @anchor gGrid2DAStar
       @par Short description
       A* with the octile heuristic on the 8-connected grid of cell centres (moves cost 1 and sqrt(2)
       cells; no corner cutting unless `corner_cutting` is set). The state space is
       RealVectorStateSpace(2) (Grid2DProblem). The start and goal are joined to the centres of
       their cells by straight motions checked with the SpaceInformation's motion validator. When the
       goal is unreachable (or the termination condition stops the search), the path to the expanded
       cell nearest to the goal state is an approximate solution.

       Goals: GoalState, or a GoalSampleableRegion (one valid sampled goal state is the target).
       The grid comes from the constructor, setGrid(), or the validity checker when it is a
       GridValidityChecker. `corner_cutting` should match the problem's GridMotionValidator
       (a mismatch is logged: with corner cutting on and the validator strict, paths may fail
       PathGeometric::check()).

       @par External documentation
       P. E. Hart, N. J. Nilsson, B. Raphael, A Formal Basis for the Heuristic Determination of
       Minimum Cost Paths, IEEE TSSC 4(2), 1968.
    */
    /** \brief 8-connected grid A* */
    class Grid2DAStar : public DiscreteSearchPlanner
    {
    public:
        /** \brief Constructor; @p grid may be null (then taken from the validity checker). */
        explicit Grid2DAStar(const ompl::base::SpaceInformationPtr &si, GridPtr grid = nullptr);
        ~Grid2DAStar() override;

        void setup() override;

        /** \brief The grid to plan on (in the frame of the state space). Takes effect at setup(). */
        void setGrid(GridPtr grid);
        const GridPtr &getGrid() const
        {
            return grid_;
        }
        /** \brief Allow diagonal moves past occupied corners. */
        void setCornerCutting(bool allow);
        bool getCornerCutting() const
        {
            return cornerCutting_;
        }
    protected:
        /** \brief One grid query, as solveImpl() hands it to searchGrid(). */
        struct GridQuery
        {
            int startId;
            int goalId;
            int goalX, goalY;
            /** The target state (the exact goal) of the query. */
            const ompl::base::State *target;
            /** Goal test; also counts expansions and tracks the expanded cell nearest the target. */
            std::function<bool(int)> isGoal;
            /** The nearest expanded cell so far (valid after the search): an approximate path's end. */
            const int *nearest;
            search::SearchOptions options;  ///< weight, stop callback (the termination condition), interval
        };
        /** \brief What searchGrid() found: the result (found / stopped / expansions) and the grid path
            (start anchor ... goal anchor, or ... the cell an approximate solution ends at). */
        struct GridOutcome
        {
            search::SearchResult result;
            std::vector<int> ids;
        };
        /** \brief The search itself (A* with the octile heuristic); derived planners replace it
            (Grid2DAVINRollout). solveImpl() times it as the search time. */
        virtual GridOutcome searchGrid(const GridQuery &query);
        /** \brief Called at the start of every solve() (before any early return): per-query resets of
            derived planners. */
        virtual void beginQuery()
        {
        }

        ompl::base::PlannerStatus solveImpl(const ompl::base::PlannerTerminationCondition &ptc) override;
        /** \brief Nearest free cell joined to @p state by a valid motion (the cell and its 8 neighbours). */
        bool findAnchor(const ompl::base::State *state, bool fromState, int &ix, int &iy, bool &exact,
                        bool &anyFree) const;

        GridPtr givenGrid_;
        GridPtr grid_;
        LatticeFrame frame_;
        std::unique_ptr<search::Grid2DEnvironment> env_;
        std::unique_ptr<search::AStar<search::Grid2DEnvironment>> astar_;
        bool cornerCutting_{false};
    };

    /** \brief Shared pointer to a Grid2DAStar. */
    using Grid2DAStarPtr = std::shared_ptr<Grid2DAStar>;
}  // namespace avin::planning
