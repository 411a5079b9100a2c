#include "avin/ompl/lattice_frame.h"

#include <algorithm>

#include <ompl/base/spaces/SE2StateSpace.h>

#include "avin/grid/error.h"

namespace avin::planning
{
    LatticeFrame::LatticeFrame(double resolution, double originX, double originY, int width, int height,
                               int numHeadings)
      : resolution_(resolution)
      , originX_(originX)
      , originY_(originY)
      , width_(width)
      , height_(height)
      , numHeadings_(numHeadings)
    {
        if (!(resolution > 0.0) || !std::isfinite(resolution))
            throw InputError("LatticeFrame: resolution must be finite and > 0, got " + std::to_string(resolution));
        if (!std::isfinite(originX) || !std::isfinite(originY))
            throw InputError("LatticeFrame: origin must be finite");
        if (width < 0 || height < 0)
            throw InputError("LatticeFrame: negative size");
        if (numHeadings < 1)
            throw InputError("LatticeFrame: numHeadings must be >= 1, got " + std::to_string(numHeadings));
    }

    LatticeFrame LatticeFrame::fromGrid(const grid::OccupancyGrid &grid, int numHeadings)
    {
        return LatticeFrame(grid.resolution(), grid.originX(), grid.originY(), grid.width(), grid.height(),
                            numHeadings);
    }

    void LatticeFrame::cellOf(double x, double y, int &ix, int &iy) const
    {
        double cx, cy;
        toCellCoords(x, y, cx, cy);
        // Clamp before converting so that the conversion is defined for any input.
        ix = static_cast<int>(std::clamp(std::floor(cx), -1.0e9, 1.0e9));
        iy = static_cast<int>(std::clamp(std::floor(cy), -1.0e9, 1.0e9));
    }

    double LatticeFrame::normalizeYaw(double yaw)
    {
        double v = std::fmod(yaw + M_PI, 2.0 * M_PI);
        if (v < 0.0)
            v += 2.0 * M_PI;
        v -= M_PI;
        // fmod may land exactly on +pi after the shift back for inputs just below -pi.
        return v >= M_PI ? v - 2.0 * M_PI : v;
    }

    double LatticeFrame::headingYaw(int k) const
    {
        const int h = wrapHeading(k);
        double yaw = h * headingStep();
        if (2 * h >= numHeadings_)
            yaw -= 2.0 * M_PI;
        return yaw;
    }

    int LatticeFrame::nearestHeading(double yaw) const
    {
        if (!std::isfinite(yaw))
            return 0;
        const double k = std::round(normalizeYaw(yaw) / headingStep());
        return wrapHeading(static_cast<int>(k));
    }

    LatticePose LatticeFrame::nearestPose(double x, double y, double yaw) const
    {
        LatticePose p;
        cellOf(x, y, p.ix, p.iy);
        p.heading = nearestHeading(yaw);
        return p;
    }

    void LatticeFrame::poseOf(const LatticePose &p, double &x, double &y, double &yaw) const
    {
        cellCenter(p.ix, p.iy, x, y);
        yaw = headingYaw(p.heading);
    }

    void LatticeFrame::readSE2(const ompl::base::State *state, double &x, double &y, double &yaw)
    {
        const auto *s = state->as<ompl::base::SE2StateSpace::StateType>();
        x = s->getX();
        y = s->getY();
        yaw = s->getYaw();
    }

    void LatticeFrame::writeSE2(ompl::base::State *state, double x, double y, double yaw)
    {
        auto *s = state->as<ompl::base::SE2StateSpace::StateType>();
        s->setXY(x, y);
        s->setYaw(normalizeYaw(yaw));
    }

    void LatticeFrame::toState(const LatticePose &p, ompl::base::State *state) const
    {
        double x, y, yaw;
        poseOf(p, x, y, yaw);
        auto *s = state->as<ompl::base::SE2StateSpace::StateType>();
        s->setXY(x, y);
        s->setYaw(yaw);  // already in [-pi, pi)
    }

    LatticePose LatticeFrame::nearestPose(const ompl::base::State *state) const
    {
        double x, y, yaw;
        readSE2(state, x, y, yaw);
        return nearestPose(x, y, yaw);
    }
}  // namespace avin::planning
