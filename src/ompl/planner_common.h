#pragma once
// Internal helpers shared by the grid/lattice planners of the OMPL layer.
#include <chrono>
#include <string>

#include <ompl/base/Planner.h>
#include <ompl/util/Console.h>

namespace avin::planning::detail
{
    /** Termination polls: every this many expansions (search::SearchOptions::checkInterval). */
    constexpr std::size_t CHECK_INTERVAL = 256;
    /** Two states closer than this [SE(2) distance] are the same pose (no connecting motion). */
    constexpr double SAME_STATE_DISTANCE = 1e-12;

    /** The first start state of @p pdef inside the bounds and valid; nullptr (logged) if none. Reads the
     *  problem definition directly, so repeated solve() calls without clear() see the same start. */
    const ompl::base::State *firstValidStart(const std::string &planner, const ompl::base::SpaceInformationPtr &si,
                                             const ompl::base::ProblemDefinitionPtr &pdef);

    enum class GoalLookup
    {
        Found,
        Invalid,
        Unrecognized
    };

    /** The state to plan to: a GoalState's state, or a valid state sampled from a GoalSampleableRegion
     *  (kept in @p sampled, allocated here, until the caller frees it). */
    GoalLookup targetState(const std::string &planner, const ompl::base::SpaceInformationPtr &si,
                           const ompl::base::Goal *goal, ompl::base::State *&sampled, const ompl::base::State *&target);

    /** Runs @p body, turning any exception into a logged PlannerStatus::CRASH (after @p cleanup), so
     *  one bad run never escapes solve() and aborts a benchmark. */
    template <class Body, class Cleanup>
    ompl::base::PlannerStatus guardedSolve(const std::string &planner, Body &&body, Cleanup &&cleanup)
    {
        try
        {
            return body();
        }
        catch (const std::exception &e)
        {
            OMPL_ERROR("%s: %s", planner.c_str(), e.what());
        }
        catch (...)
        {
            OMPL_ERROR("%s: unknown exception", planner.c_str());
        }
        cleanup();
        return ompl::base::PlannerStatus::CRASH;
    }

    inline double secondsSince(std::chrono::steady_clock::time_point t0)
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
}  // namespace avin::planning::detail
