#include "avin/ompl/grid2d_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avin/grid/error.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    namespace
    {
        void readXY(const ob::State *s, double &x, double &y)
        {
            const auto *r = s->as<ob::RealVectorStateSpace::StateType>();
            x = r->values[0];
            y = r->values[1];
        }
        // Tolerance [cells] of the segment walk: cell-centre motions are never ambiguous.
        constexpr double SEGMENT_EPS = 1e-9;
    }  // namespace

    GridValidityChecker::GridValidityChecker(const ob::SpaceInformationPtr &si, GridPtr grid)
      : ob::StateValidityChecker(si), grid_(std::move(grid))
    {
        if (!grid_ || grid_->width() <= 0 || grid_->height() <= 0)
            throw InputError("GridValidityChecker: empty grid");
        frame_ = LatticeFrame::fromGrid(*grid_, 1);
    }

    bool GridValidityChecker::isValid(const ob::State *state) const
    {
        double x, y;
        readXY(state, x, y);
        if (!std::isfinite(x) || !std::isfinite(y) || !si_->satisfiesBounds(state))
            return false;
        int ix, iy;
        frame_.cellOf(x, y, ix, iy);
        return !grid_->occupied(ix, iy);
    }

    GridMotionValidator::GridMotionValidator(const ob::SpaceInformationPtr &si, GridPtr grid, bool allowCornerCutting)
      : ob::MotionValidator(si), grid_(std::move(grid)), allowCornerCutting_(allowCornerCutting)
    {
        if (!grid_ || grid_->width() <= 0 || grid_->height() <= 0)
            throw InputError("GridMotionValidator: empty grid");
        frame_ = LatticeFrame::fromGrid(*grid_, 1);
    }

    bool GridMotionValidator::segmentFree(double x0, double y0, double x1, double y1) const
    {
        double u0, v0, u1, v1;
        frame_.toCellCoords(x0, y0, u0, v0);
        frame_.toCellCoords(x1, y1, u1, v1);
        if (!std::isfinite(u0) || !std::isfinite(v0) || !std::isfinite(u1) || !std::isfinite(v1))
            return false;
        // Cells [ix - e, ix + 1 + e] x [iy - e, iy + 1 + e] that meet the segment: e > 0 also finds cells
        // touched at a corner or along an edge (no corner cutting), e < 0 only cells entered.
        const double e = allowCornerCutting_ ? -SEGMENT_EPS : SEGMENT_EPS;
        const double xmin = std::min(u0, u1), xmax = std::max(u0, u1);
        // A segment leaving the map (plus one cell of margin) touches outside cells, which are occupied.
        const double limit = std::max(grid_->width(), grid_->height()) + 2.0;
        if (xmin < -limit || xmax > limit || std::min(v0, v1) < -limit || std::max(v0, v1) > limit)
            return false;
        const int ixLo = static_cast<int>(std::ceil(xmin - 1.0 - e)), ixHi = static_cast<int>(std::floor(xmax + e));
        for (int ix = ixLo; ix <= ixHi; ++ix)
        {
            const double xa = std::max(xmin, ix - e), xb = std::min(xmax, ix + 1.0 + e);
            if (xa > xb)
                continue;
            double ya, yb;
            if (u1 == u0)
            {
                ya = std::min(v0, v1);
                yb = std::max(v0, v1);
            }
            else
            {
                const double k = (v1 - v0) / (u1 - u0);
                const double ka = v0 + (xa - u0) * k, kb = v0 + (xb - u0) * k;
                ya = std::min(ka, kb);
                yb = std::max(ka, kb);
            }
            const int iyLo = static_cast<int>(std::ceil(ya - 1.0 - e)), iyHi = static_cast<int>(std::floor(yb + e));
            for (int iy = iyLo; iy <= iyHi; ++iy)
                if (grid_->occupied(ix, iy))
                    return false;
        }
        return true;
    }

    bool GridMotionValidator::checkMotion(const ob::State *s1, const ob::State *s2) const
    {
        double x0, y0, x1, y1;
        readXY(s1, x0, y0);
        readXY(s2, x1, y1);
        const bool ok = si_->isValid(s2) && segmentFree(x0, y0, x1, y1);
        ok ? ++valid_ : ++invalid_;
        return ok;
    }

    bool GridMotionValidator::checkMotion(const ob::State *s1, const ob::State *s2,
                                          std::pair<ob::State *, double> &lastValid) const
    {
        if (checkMotion(s1, s2))
            return true;
        double x0, y0, x1, y1;
        readXY(s1, x0, y0);
        readXY(s2, x1, y1);
        // Largest free prefix by bisection (60 halvings: double precision).
        double lo = 0.0, hi = 1.0;
        for (int i = 0; i < 60; ++i)
        {
            const double mid = 0.5 * (lo + hi);
            if (segmentFree(x0, y0, x0 + mid * (x1 - x0), y0 + mid * (y1 - y0)))
                lo = mid;
            else
                hi = mid;
        }
        if (lastValid.first != nullptr)
            si_->getStateSpace()->interpolate(s1, s2, lo, lastValid.first);
        lastValid.second = lo;
        return false;
    }

    Grid2DProblem::Grid2DProblem(const grid::OccupancyGrid &map, double resolution, bool allowCornerCutting)
    {
        if (map.width() <= 0 || map.height() <= 0)
            throw InputError("Grid2DProblem: the map is empty");
        if (!std::isfinite(resolution) || resolution < 0.0)
            throw InputError("Grid2DProblem: resolution must be finite and >= 0 (0 = the map's)");
        const double res = resolution > 0.0 ? resolution : map.resolution();
        if (res < map.resolution() * (1.0 - 1e-9))
            throw InputError("Grid2DProblem: planning resolution " + std::to_string(res) +
                             " m is finer than the map's " + std::to_string(map.resolution()) + " m");
        grid_ = std::make_shared<const grid::OccupancyGrid>(
            std::abs(res - map.resolution()) <= map.resolution() * 1e-9 ? map : map.resampled(res));
        frame_ = LatticeFrame::fromGrid(*grid_, 1);

        space_ = std::make_shared<ob::RealVectorStateSpace>(2);
        ob::RealVectorBounds bounds(2);
        bounds.setLow(0, frame_.minX());
        bounds.setHigh(0, frame_.maxX());
        bounds.setLow(1, frame_.minY());
        bounds.setHigh(1, frame_.maxY());
        space_->setBounds(bounds);
        si_ = std::make_shared<ob::SpaceInformation>(space_);
        si_->setStateValidityChecker(std::make_shared<GridValidityChecker>(si_, grid_));
        validator_ = std::make_shared<GridMotionValidator>(si_, grid_, allowCornerCutting);
        si_->setMotionValidator(validator_);
        // Interpolation (PathGeometric::interpolate, Benchmark's strict check) at <= 1/4 cell.
        const double diag = std::hypot(frame_.maxX() - frame_.minX(), frame_.maxY() - frame_.minY());
        si_->setStateValidityCheckingResolution(
            std::clamp(0.25 * frame_.resolution() / diag, 4.0 * std::numeric_limits<double>::epsilon(), 0.5));
        si_->setup();
    }

    ob::ScopedState<ob::RealVectorStateSpace> Grid2DProblem::state(double x, double y) const
    {
        ob::ScopedState<ob::RealVectorStateSpace> s(space_);
        s->values[0] = x;
        s->values[1] = y;
        return s;
    }

    ob::ScopedState<ob::RealVectorStateSpace> Grid2DProblem::cellState(int ix, int iy) const
    {
        double x, y;
        frame_.cellCenter(ix, iy, x, y);
        return state(x, y);
    }
}  // namespace avin::planning
