#pragma once
// Motion validation for the wheeled footprint: a straight SE(2) motion (StateSpace::interpolate)
// is checked at poses spaced so that neither the base translation nor the arc of the outermost
// wheel exceeds sweepStep cells per step: the same poses the search layer's lattice checks.
#include <ompl/base/MotionValidator.h>

namespace avin::planning
{
    /** Checks the swept footprint of a motion at <= sweepStep cells of wheel travel per step. */
    class FootprintMotionValidator : public ompl::base::MotionValidator
    {
    public:
        /** @param resolution cell size [m]; @param wheelRadius lever arm of a turn [m];
         *  @param sweepStep cells of travel between checked poses (e.g. 0.25). */
        FootprintMotionValidator(const ompl::base::SpaceInformationPtr &si, double resolution, double wheelRadius,
                                 double sweepStep);
        FootprintMotionValidator(ompl::base::SpaceInformation *si, double resolution, double wheelRadius,
                                 double sweepStep);

        /** Assumes s1 is valid (OMPL convention); checks s2 and the poses between. */
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                         std::pair<ompl::base::State *, double> &lastValid) const override;

        /** Number of steps (checked poses after s1) the motion s1 -> s2 is split into. */
        unsigned int stepCount(const ompl::base::State *s1, const ompl::base::State *s2) const;

        double stepLength() const
        {
            return stepLength_;
        }
        double wheelRadius() const
        {
            return wheelRadius_;
        }

    private:
        double stepLength_;  // metres of wheel travel per step
        double wheelRadius_;
    };
}  // namespace avin::planning
