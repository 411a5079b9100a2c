// Test fixture: a tiny planner plugin registering "straightline" (start -> goal in one motion when
// the motion is valid). Built several times with compile definitions (tests/ompl/test_plugin.cpp):
//   (none)                                      the good plugin
//   AVIN_PLUGIN_BUILD_ABI_VERSION=999           reports a wrong plugin ABI
//   AVIN_PLUGIN_BUILD_OMPL_VERSION_VALUE=...    reports another OMPL
//   AVIN_FIXTURE_NO_ENTRY                       exports no avin_planner_plugin
//   AVIN_FIXTURE_DUPLICATE                      also registers "rrtconnect" (a key the host has)
//   AVIN_FIXTURE_UNRESOLVED                     references a symbol nothing defines
// It links only libompl: a plugin needs no symbol of AVIN-OMPL (PlannerRegistrar is an interface).
#include <ompl/base/Planner.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/geometric/PathGeometric.h>

#include "avin/ompl/plugin.h"

namespace
{
    namespace ob = ompl::base;

    class StraightLine : public ob::Planner
    {
    public:
        explicit StraightLine(const ob::SpaceInformationPtr &si) : ob::Planner(si, "StraightLine")
        {
            specs_.recognizedGoal = ob::GOAL_STATE;
            declareParam<double>("max_length", this, &StraightLine::setMaxLength, &StraightLine::getMaxLength, "0.:1.:1000.");
            addPlannerProgressProperty("attempts INTEGER", [this] { return std::to_string(attempts_); });
        }
        void setMaxLength(double v)
        {
            maxLength_ = v;
        }
        double getMaxLength() const
        {
            return maxLength_;
        }
        ob::PlannerStatus solve(const ob::PlannerTerminationCondition &) override
        {
            checkValidity();
            ++attempts_;
            const ob::State *start = pis_.nextStart();
            const auto *goal = pdef_->getGoal()->as<ob::GoalState>();
            if (start == nullptr || goal == nullptr)
                return ob::PlannerStatus::INVALID_START;
            if (si_->distance(start, goal->getState()) > maxLength_ || !si_->checkMotion(start, goal->getState()))
                return ob::PlannerStatus::TIMEOUT;
            auto path = std::make_shared<ompl::geometric::PathGeometric>(si_, start, goal->getState());
            pdef_->addSolutionPath(path, false, 0.0, getName());
            return ob::PlannerStatus::EXACT_SOLUTION;
        }
        void clear() override
        {
            Planner::clear();
            attempts_ = 0;
        }

    private:
        double maxLength_{1e9};
        int attempts_{0};
    };

    void registerFixture(avin::planning::PlannerRegistrar &r)
    {
        r.add<StraightLine>("straightline", "test fixture: start to goal in one straight motion");
#ifdef AVIN_FIXTURE_DUPLICATE
        r.add<StraightLine>("rrtconnect", "test fixture: a key the host already has");
#endif
    }
}  // namespace

#ifdef AVIN_FIXTURE_UNRESOLVED
extern "C" int avin_fixture_symbol_that_nothing_defines();
extern "C" __attribute__((visibility("default"))) int avin_fixture_uses_unresolved()
{
    return avin_fixture_symbol_that_nothing_defines();
}
#endif

#ifndef AVIN_FIXTURE_NO_ENTRY
AVIN_PLANNER_PLUGIN("straightline_fixture", "1.0", registerFixture)
#else
extern "C" __attribute__((visibility("default"))) int avin_fixture_not_a_plugin()
{
    (void)&registerFixture;
    return 0;
}
#endif
