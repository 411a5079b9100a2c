#pragma once
// DiscreteSearchPlanner: what the planners that search a discretisation (the 2D grid, the SE(2)
// lattice) share as OMPL planners: the goal and start lookup, the solution they keep, the
// "weight" parameter, the expansion and search-time counters, and solve()'s exception guard.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

namespace avin::planning
{
    /** \brief Base of Grid2DAStar and LatticeAStar (and the planners derived from them).

        Derived planners implement solveImpl(); solve() runs it and turns any exception into a logged
        PlannerStatus::CRASH. The kept solution (states from the start to the goal or to the end of an
        approximate solution) is what getPlannerData() reports. */
    class DiscreteSearchPlanner : public ompl::base::Planner
    {
    public:
        ~DiscreteSearchPlanner() override;

        using Planner::solve;
        ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition &ptc) override;
        void clear() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;
        /** \brief Also forgets a goal state sampled from the previous problem's goal region. */
        void setProblemDefinition(const ompl::base::ProblemDefinitionPtr &pdef) override;

        /** \brief Weighted search: f = g + weight * h, weight >= 1 (1 = optimal on the discretisation).
            @throws std::invalid_argument for weight < 1 or non-finite (so params().setParam returns
            false and keeps the old value). */
        void setWeight(double weight);
        /** \brief The heuristic weight. */
        double getWeight() const
        {
            return weight_;
        }
        /** \brief States expanded by the last solve() (live while it runs). */
        std::size_t getExpansions() const
        {
            return expansions_.load(std::memory_order_relaxed);
        }
        /** \brief Why the last setup() failed (a model, calibration or state space that does not
            fit), or empty. setup() does not throw (OMPL's Benchmark calls it outside its try block);
            solve() reports CRASH while this is set. */
        const std::string &getSetupError() const
        {
            return setupError_;
        }
        /** \brief Seconds spent in the search of the last solve(). */
        double getSearchTime() const
        {
            return searchTime_.load(std::memory_order_relaxed);
        }

    protected:
        /** \brief Declares the "weight" parameter and the "expansions" and "search time" progress
            properties. */
        DiscreteSearchPlanner(const ompl::base::SpaceInformationPtr &si, const std::string &name);

        /** \brief The solve() body; exceptions are caught by solve(). */
        virtual ompl::base::PlannerStatus solveImpl(const ompl::base::PlannerTerminationCondition &ptc) = 0;
        /** \brief Frees the kept solution (and, in derived planners, per-query data). */
        virtual void freeMemory();

        /** \brief The states to plan from and to: the first valid start, and the goal state (a
            GoalState's, or one valid state sampled from a GoalSampleableRegion). On failure returns
            false with the status to report (logged). */
        bool findStartAndTarget(const ompl::base::State *&start, const ompl::base::State *&target,
                                ompl::base::PlannerStatus &status);
        /** \brief The path of a discrete solution: @p start, the @p count discrete states (state i
            written by @p toState), then @p target when @p goalAppended. The first discrete state is
            left out when it is the start itself (@p startExact), the last when it is the appended
            target (@p goalExact). */
        std::shared_ptr<ompl::geometric::PathGeometric>
        anchoredPath(const ompl::base::State *start, std::size_t count, bool startExact, bool goalExact,
                     const ompl::base::State *target, bool goalAppended,
                     const std::function<void(std::size_t, ompl::base::State *)> &toState) const;
        /** \brief Adds @p path to the problem definition and keeps its states; it is exact when
            @p goalAppended (the target state ends it) and its last state satisfies the goal.
            Returns true when the solution is approximate. */
        bool addSolution(const std::shared_ptr<ompl::geometric::PathGeometric> &path, bool goalAppended);

        std::string setupError_;
        double weight_{1.0};
        ompl::base::State *sampledGoal_{nullptr};
        std::vector<ompl::base::State *> solution_;
        bool solutionExact_{false};
        std::atomic<std::size_t> expansions_{0};
        std::atomic<double> searchTime_{0.0};

    private:
        void freeSampledGoal();
    };
}  // namespace avin::planning
