#pragma once
// LatticeAStar: A* over the SE(2) lattice of the AVIN paper, as an OMPL planner.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avin/ompl/discrete_search_planner.h"
#include "avin/ompl/footprint_world.h"
#include "avin/ompl/lattice_frame.h"
#include "avin/search/astar.h"
#include "avin/search/se2_lattice.h"

namespace avin::planning
{
    /**
       @anchor gLatticeAStar
       @par Short description
       A* over the SE(2) lattice aligned with the map cells: the base centre at cell centres,
       numHeadings headings (16), motions = 8 translations keeping the heading + turns in place by one
       heading. Optimal on the lattice for the admissible heuristics (weight 1); weighted A* with
       weight > 1 (cost <= weight * optimal). Motions are checked with the search layer's rasterised
       footprint (FootprintMotionValidator checks the same motions' swept area with the exact hull test).

       The start state is snapped to the nearest valid lattice pose that a valid motion reaches (the
       cells around it, headings +-1), and that motion is prepended; likewise the goal: the lattice
       search ends at a lattice pose near the goal and the exact goal state is appended when the
       motion to it is valid. When the lattice cannot reach the goal (or the termination condition
       stops the search) the path to the expanded pose nearest to the goal state (SE(2) distance) is
       reported as an approximate solution.

       Goals: ompl::base::GoalState, or any GoalSampleableRegion (one valid goal state is sampled and
       used as the target; the solution is exact when it satisfies the goal).

       The planner needs a FootprintWorld: given to the constructor or setWorld(), or taken from the
       SpaceInformation's validity checker when that is a FootprintValidityChecker (what
       FootprintProblem sets up), so `std::make_shared<LatticeAStar>(si)` works as a PlannerAllocator.

       @par External documentation
       D. Schleich, T. Klamt, S. Behnke, Value Iteration Networks on Multiple Levels of Abstraction,
       RSS 2019 (the lattice and its costs). P. E. Hart, N. J. Nilsson, B. Raphael, A Formal Basis for
       the Heuristic Determination of Minimum Cost Paths, IEEE TSSC 4(2), 1968.
    */
    /** \brief A* over the SE(2) footprint lattice */
    class LatticeAStar : public DiscreteSearchPlanner
    {
    public:
        /** \brief Constructor; @p world may be null (then taken from the validity checker in setup()). */
        explicit LatticeAStar(const ompl::base::SpaceInformationPtr &si, FootprintWorldPtr world = nullptr);
        ~LatticeAStar() override;

        void clear() override;
        void setup() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;

        /** \brief The world to plan in (map, footprint, lattice). Takes effect at the next setup(). */
        void setWorld(FootprintWorldPtr world);
        /** \brief The world in use (null before setup() if none was given). */
        const FootprintWorldPtr &getWorld() const
        {
            return world_;
        }

        /** \brief Heuristic: zero | octile | octile_turn | dijkstra2d | dijkstra2d_turn | footprint2d |
            footprint2d_turn (see search::SE2Heuristic). @throws std::invalid_argument for an unknown name (so
            params().setParam("heuristic", ...) returns false and keeps the old value). */
        void setHeuristic(const std::string &name);
        /** \brief The heuristic's name. */
        std::string getHeuristic() const;

        /** \brief Successors generated (pushed on OPEN) by the last solve(). */
        std::size_t getGenerated() const
        {
            return generated_;
        }
        /** \brief Seconds spent building the heuristic of the last solve(). */
        double getHeuristicTime() const
        {
            return heuristicTime_.load(std::memory_order_relaxed);
        }
        /** \brief Cells of the 2D heuristic field the last solve() searched (it grows lazily, as the
            lattice search asks; 0 for the closed-form heuristics). */
        std::size_t getFieldCells() const
        {
            return fieldCells_.load(std::memory_order_relaxed);
        }
        /** \brief Lattice cost [m] of the lattice part of the last solution (NaN if none). */
        double getLatticeCost() const
        {
            return latticeCost_.load(std::memory_order_relaxed);
        }
        /** \brief Lattice poses of the last solution's lattice part (start anchor ... goal anchor). */
        const std::vector<LatticePose> &getLatticePath() const
        {
            return latticePath_;
        }

    protected:
        /** \brief One lattice query, as solveImpl() hands it to searchLattice(). */
        struct LatticeQuery
        {
            int startId;
            int goalId;
            LatticePose goal;
            /** Goal test; also counts expansions and tracks the expanded pose nearest the target. */
            std::function<bool(int)> isGoal;
            /** The nearest expanded pose so far (valid after the search): an approximate path's end. */
            const int *nearest;
            search::SearchOptions options;  ///< weight, stop callback, check interval
        };
        /** \brief What searchLattice() found: the search result, and the lattice path and its cost
            in cells (to the goal, or to *query.nearest when the goal was not reached). */
        struct LatticeOutcome
        {
            search::SearchResult result;
            std::vector<int> ids;
            double cost{search::INFINITE_COST};
        };
        /** \brief The outcome of a query whose time limit came while its heuristic field was being
            built (no search ran): solve() reports TIMEOUT. */
        static LatticeOutcome stoppedOutcome()
        {
            LatticeOutcome out;
            out.result.stopped = true;
            return out;
        }
        /** \brief The search itself (A* with the configured heuristic and weight); derived planners
            replace it (AVINGuidedSearch). Sets the heuristic time. */
        virtual LatticeOutcome searchLattice(const LatticeQuery &query);

        /** \brief The query's heuristic of @p kind; a 2D field grows lazily, towards the start, as the
            search asks for it, and polls the query's stop callback. */
        search::SE2Heuristic lazyHeuristic(const LatticeQuery &query, search::SE2Heuristic::Kind kind) const;

        ompl::base::PlannerStatus solveImpl(const ompl::base::PlannerTerminationCondition &ptc) override;
        /** \brief Finds the nearest valid lattice pose connected to @p state by a valid motion (from
            the state when @p fromState, else to it). Sets @p exact when the pose equals the state. */
        bool findAnchor(const ompl::base::State *state, bool fromState, LatticePose &pose, bool &exact,
                        bool &anyValidPose) const;
        /** \brief Frees the solution states and the lattice path. */
        void freeMemory() override;

        FootprintWorldPtr world_;
        FootprintWorldPtr givenWorld_;
        std::unique_ptr<search::AStar<search::SE2LatticeEnvironment>> astar_;
        search::SE2Heuristic::Kind heuristic_{search::SE2Heuristic::Kind::Dijkstra2DTurn};
        std::vector<LatticePose> latticePath_;
        std::size_t generated_{0};
        std::atomic<double> heuristicTime_{0.0};
        std::atomic<std::size_t> fieldCells_{0};
        std::atomic<double> latticeCost_;
    };

    /** \brief Shared pointer to a LatticeAStar. */
    using LatticeAStarPtr = std::shared_ptr<LatticeAStar>;
}  // namespace avin::planning
