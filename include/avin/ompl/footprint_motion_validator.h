#pragma once
// Motion validation for the wheeled footprint: a straight SE(2) motion (StateSpace::interpolate:
// simultaneous linear translation and shortest-way rotation) is split into steps of at most
// sweepStep cells of wheel travel (the base translation and the arc of the outermost wheel; the
// same split as the search layer's lattice), and the CONTINUOUS sweep of every wheel box over each
// step is checked against the occupied cells of the planning grid: conservatively, never by
// sampling poses (see footprint_motion_validator.cpp for the argument).
#include <vector>

#include <ompl/base/MotionValidator.h>

#include "avin/ompl/footprint_world.h"

namespace avin::planning
{
    /** Checks the swept wheel area of a motion exactly (translation) or conservatively (rotation). */
    class FootprintMotionValidator : public ompl::base::MotionValidator
    {
    public:
        /** The grid, footprint and sweep step come from @p world (the validity checker's world).
         *  @throws avin::InputError on a world without wheels or with a bad sweep step. */
        FootprintMotionValidator(const ompl::base::SpaceInformationPtr &si, FootprintWorldPtr world);
        FootprintMotionValidator(ompl::base::SpaceInformation *si, FootprintWorldPtr world);

        /** Checks s2 with the state validity checker (bounds, FCL) and the swept wheel area from s1 to
         *  s2 against the grid; s1 is assumed valid (OMPL convention; its wheel boxes are part of the
         *  first step's sweep, so a colliding s1 is rejected too). */
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        /** As above; on failure lastValid is the start of the first step whose sweep is not free
         *  (a pose whose wheel boxes lie inside the previous, free, sweep). */
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                         std::pair<ompl::base::State *, double> &lastValid) const override;

        /** Number of steps the motion s1 -> s2 is split into (each checked as one swept area). */
        unsigned int stepCount(const ompl::base::State *s1, const ompl::base::State *s2) const;

        /** The swept check alone for metric poses (no validity-checker call): true when no wheel box
         *  shares an area with an occupied cell, or leaves the map, anywhere on the motion
         *  (x1, y1, yaw1) -> (x1 + dx, y1 + dy, yaw1 + dyaw) split into @p steps steps (dyaw signed,
         *  as travelled). @p firstBlocked (optional) receives the index (0-based) of the first step
         *  whose sweep is not free. */
        bool sweepFree(double x1, double y1, double yaw1, double dx, double dy, double dyaw, unsigned int steps,
                       unsigned int *firstBlocked = nullptr) const;

        /** Metres of wheel travel per step. */
        double stepLength() const
        {
            return stepLength_;
        }
        double wheelRadius() const
        {
            return wheelRadius_;
        }
        const FootprintWorldPtr &world() const
        {
            return world_;
        }

    private:
        struct Wheel
        {
            double x, y;      // centre in the robot frame [cells]
            double cosYaw, sinYaw;  // of the box's own yaw
            double hx, hy;    // half extents [cells]
            double radius;    // farthest box point from the base centre [cells]
        };
        /** One step: hull of the wheel's 8 corners at both ends, inflated by @p inflate cells. */
        bool hullFree(const double *px, const double *py, double inflate) const;
        void wheelCorners(double cx, double cy, double c, double s, const Wheel &w, double *px, double *py) const;

        FootprintWorldPtr world_;
        std::vector<Wheel> wheels_;
        double stepLength_;  // metres of wheel travel per step
        double wheelRadius_;
    };
}  // namespace avin::planning
