#include "avin/ompl/footprint_motion_validator.h"

#include <algorithm>
#include <cmath>

#include <ompl/base/SpaceInformation.h>

#include "avin/grid/error.h"
#include "avin/ompl/lattice_frame.h"

namespace avin::planning
{
    namespace
    {
        double checkedStep(double resolution, double sweepStep)
        {
            if (!(resolution > 0.0) || !std::isfinite(resolution) || !(sweepStep > 0.0) || sweepStep > 1.0)
                throw InputError("FootprintMotionValidator: resolution must be > 0 and sweepStep in (0, 1]");
            return resolution * sweepStep;
        }
    }  // namespace

    FootprintMotionValidator::FootprintMotionValidator(const ompl::base::SpaceInformationPtr &si, double resolution,
                                                       double wheelRadius, double sweepStep)
      : FootprintMotionValidator(si.get(), resolution, wheelRadius, sweepStep)
    {
    }

    FootprintMotionValidator::FootprintMotionValidator(ompl::base::SpaceInformation *si, double resolution,
                                                       double wheelRadius, double sweepStep)
      : ompl::base::MotionValidator(si), stepLength_(checkedStep(resolution, sweepStep)), wheelRadius_(wheelRadius)
    {
        if (!(wheelRadius >= 0.0) || !std::isfinite(wheelRadius))
            throw InputError("FootprintMotionValidator: wheelRadius must be finite and >= 0");
    }

    unsigned int FootprintMotionValidator::stepCount(const ompl::base::State *s1, const ompl::base::State *s2) const
    {
        double x1, y1, t1, x2, y2, t2;
        LatticeFrame::readSE2(s1, x1, y1, t1);
        LatticeFrame::readSE2(s2, x2, y2, t2);
        const double dxy = std::hypot(x2 - x1, y2 - y1);
        // SO(2) interpolates along the shorter arc.
        const double dyaw = std::abs(LatticeFrame::normalizeYaw(t2 - t1));
        // Same rounding as the lattice (search::SE2LatticeGeometry): a whole number of steps stays whole.
        const double n =
            std::max({1.0, std::ceil(dxy / stepLength_ - 1e-9), std::ceil(wheelRadius_ * dyaw / stepLength_ - 1e-9)});
        if (!std::isfinite(n) || n > 1e7)
            return 10000000u;  // absurd motion (non-finite state): checked densely rather than overflowing
        return static_cast<unsigned int>(n);
    }

    bool FootprintMotionValidator::checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const
    {
        if (!si_->isValid(s2))
        {
            ++invalid_;
            return false;
        }
        const unsigned int n = stepCount(s1, s2);
        if (n > 1)
        {
            const auto &space = si_->getStateSpace();
            ompl::base::State *tmp = si_->allocState();
            for (unsigned int i = 1; i < n; ++i)
            {
                space->interpolate(s1, s2, static_cast<double>(i) / n, tmp);
                if (!si_->isValid(tmp))
                {
                    si_->freeState(tmp);
                    ++invalid_;
                    return false;
                }
            }
            si_->freeState(tmp);
        }
        ++valid_;
        return true;
    }

    bool FootprintMotionValidator::checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                                               std::pair<ompl::base::State *, double> &lastValid) const
    {
        const unsigned int n = stepCount(s1, s2);
        const auto &space = si_->getStateSpace();
        ompl::base::State *tmp = si_->allocState();
        for (unsigned int i = 1; i <= n; ++i)
        {
            const double t = static_cast<double>(i) / n;
            if (i == n)
                si_->copyState(tmp, s2);
            else
                space->interpolate(s1, s2, t, tmp);
            if (!si_->isValid(tmp))
            {
                const double tv = static_cast<double>(i - 1) / n;
                if (lastValid.first != nullptr)
                    space->interpolate(s1, s2, tv, lastValid.first);
                lastValid.second = tv;
                si_->freeState(tmp);
                ++invalid_;
                return false;
            }
        }
        si_->freeState(tmp);
        ++valid_;
        return true;
    }
}  // namespace avin::planning
