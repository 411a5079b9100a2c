#pragma once
// Test helper shared by the OMPL tests: a state validity checker that throws, to check that planners
// turn exceptions inside solve() into PlannerStatus::CRASH.
#include <atomic>
#include <stdexcept>

#include <ompl/base/StateValidityChecker.h>

namespace avin_test
{
    /** Throws std::runtime_error from isValid() after @p after calls. */
    class ThrowingChecker : public ompl::base::StateValidityChecker
    {
    public:
        ThrowingChecker(const ompl::base::SpaceInformationPtr &si, int after)
          : ompl::base::StateValidityChecker(si), left_(after)
        {
        }
        bool isValid(const ompl::base::State *) const override
        {
            if (left_.fetch_sub(1) <= 0)
                throw std::runtime_error("validity checker failure (test)");
            return true;
        }

    private:
        mutable std::atomic<int> left_;
    };
}  // namespace avin_test
