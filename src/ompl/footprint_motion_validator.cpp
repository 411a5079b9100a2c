#include "avin/ompl/footprint_motion_validator.h"

#include <algorithm>
#include <cmath>

#include <ompl/base/SpaceInformation.h>

#include "avin/grid/error.h"
#include "avin/ompl/lattice_frame.h"

// Why the swept check is conservative (never accepts a motion whose swept wheel area shares an area
// with an occupied cell, or leaves the map):
//
// A motion is p(t) = p1 + t (p2 - p1), theta(t) = theta1 + t dTheta, t in [0, 1], with dTheta the
// signed shortest-way angle that SO2StateSpace::interpolate travels. A point q of a wheel box (robot
// frame, |q| <= r for the box's farthest point r) is at P(t) = p(t) + R(theta(t)) q. The motion is
// split into n steps [t_a, t_b] with rotation phi = |dTheta| / n each. On one step, with
// s = (t - t_a) / (t_b - t_a), the error of the linear interpolation of P's end points,
//     e(s) = P(t) - [(1 - s) P(t_a) + s P(t_b)] = R(theta(t)) q - [(1 - s) R(theta_a) q + s R(theta_b) q]
// (the translation is linear and cancels) vanishes at s = 0 and s = 1 and has |e''(s)| = |q| phi^2, so
// for every unit vector v the scalar v.e(s) has |v.e(s)| <= s (1 - s) |q| phi^2 / 2 <= r phi^2 / 8;
// taking v along e(s) gives |e(s)| <= r phi^2 / 8 =: delta. Since (1 - s) P(t_a) + s P(t_b) lies in
// the convex hull H of the box at t_a and the box at t_b, the swept area of the box over the step is
// contained in H + disc(delta). hullFree() tests H + disc(delta) against each occupied cell with
// separating axes (the cell's x and y axes and H's edge normals, every projection of H widened by
// delta): a separation on one of those axes is a true separation, so an overlap is never missed
// (the test is exact for H and conservative for the rounded corners of the disc). For a pure
// translation delta = 0 and H is exactly the swept area (box Minkowski-summed with a segment), so the
// check is exact; for a rotation it over-approximates by at most about 2 delta (the hull's chord side
// plus the disc): at the default 1/4-cell step of Centauro (phi <= 0.05 m / 0.566 m) that is about
// 1 mm. Touching (zero-width overlap within 1e-12 cells) counts as free, as in grid::boxOverlapsCell
// and the FCL checker. The map border is an obstacle: H + disc(delta) must lie inside the map.
namespace avin::planning
{
    namespace
    {
        constexpr double EPS = 1e-12;  // cells: touching counts as separated (grid::boxOverlapsCell)

        double checkedStep(double resolution, double sweepStep)
        {
            if (!(resolution > 0.0) || !std::isfinite(resolution) || !(sweepStep > 0.0) || sweepStep > 1.0)
                throw InputError("FootprintMotionValidator: resolution must be > 0 and sweepStep in (0, 1]");
            return resolution * sweepStep;
        }

        const FootprintWorld &checkedWorld(const FootprintWorldPtr &world)
        {
            if (!world)
                throw Error("FootprintMotionValidator: no world");
            if (world->footprint.wheels().empty())
                throw InputError("FootprintMotionValidator: the footprint has no wheels");
            return *world;
        }

        /** The signed rotation SO2StateSpace::interpolate travels from @p from to @p to (OMPL 1.5). */
        double so2Travel(double from, double to)
        {
            double diff = to - from;
            if (std::abs(diff) <= M_PI)
                return diff;
            return diff > 0.0 ? diff - 2.0 * M_PI : diff + 2.0 * M_PI;
        }

        inline double cross(double ax, double ay, double bx, double by, double cx, double cy)
        {
            return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        }
    }  // namespace

    FootprintMotionValidator::FootprintMotionValidator(const ompl::base::SpaceInformationPtr &si,
                                                       FootprintWorldPtr world)
      : FootprintMotionValidator(si.get(), std::move(world))
    {
    }

    FootprintMotionValidator::FootprintMotionValidator(ompl::base::SpaceInformation *si, FootprintWorldPtr world)
      : ompl::base::MotionValidator(si),
        world_(std::move(world)),
        stepLength_(checkedStep(checkedWorld(world_).grid.resolution(), world_->sweepStep)),
        wheelRadius_(world_->wheelRadius())
    {
        if (!(wheelRadius_ >= 0.0) || !std::isfinite(wheelRadius_))
            throw InputError("FootprintMotionValidator: wheelRadius must be finite and >= 0");
        const double res = world_->grid.resolution();
        for (const auto &b : world_->footprint.wheels())
        {
            Wheel w;
            w.x = b.x / res;
            w.y = b.y / res;
            w.cosYaw = std::cos(b.yaw);
            w.sinYaw = std::sin(b.yaw);
            w.hx = 0.5 * b.length / res;
            w.hy = 0.5 * b.width / res;
            w.radius = std::hypot(w.x, w.y) + std::hypot(w.hx, w.hy);
            wheels_.push_back(w);
        }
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

    void FootprintMotionValidator::wheelCorners(double cx, double cy, double c, double s, const Wheel &w, double *px,
                                                double *py) const
    {
        const double bx = cx + c * w.x - s * w.y, by = cy + s * w.x + c * w.y;
        const double ca = c * w.cosYaw - s * w.sinYaw, sa = s * w.cosYaw + c * w.sinYaw;  // the box's world yaw
        const double ux = ca * w.hx, uy = sa * w.hx;                       // half extent along the box's x
        const double vx = -sa * w.hy, vy = ca * w.hy;                      // ... and its y
        px[0] = bx + ux + vx, py[0] = by + uy + vy;
        px[1] = bx - ux + vx, py[1] = by - uy + vy;
        px[2] = bx - ux - vx, py[2] = by - uy - vy;
        px[3] = bx + ux - vx, py[3] = by + uy - vy;
    }

    bool FootprintMotionValidator::hullFree(const double *px, const double *py, double d) const
    {
        const auto &g = world_->grid;
        double minx = px[0], maxx = px[0], miny = py[0], maxy = py[0];
        for (int i = 1; i < 8; ++i)
        {
            minx = std::min(minx, px[i]);
            maxx = std::max(maxx, px[i]);
            miny = std::min(miny, py[i]);
            maxy = std::max(maxy, py[i]);
        }
        if (!(minx - d >= -EPS && miny - d >= -EPS && maxx + d <= g.width() + EPS && maxy + d <= g.height() + EPS))
            return false;  // leaves the map (or a non-finite pose)
        const int ix0 = std::max(0, static_cast<int>(std::floor(minx - d)));
        const int ix1 = std::min(g.width() - 1, static_cast<int>(std::floor(maxx + d)));
        const int iy0 = std::max(0, static_cast<int>(std::floor(miny - d)));
        const int iy1 = std::min(g.height() - 1, static_cast<int>(std::floor(maxy + d)));

        // The convex hull (Andrew's monotone chain, counter-clockwise) and its edges' support values,
        // built on the first occupied cell in the bounding box.
        bool built = false;
        int m = 0;
        double nx[8], ny[8], hmax[8], hmin[8];
        auto build = [&]() {
            int idx[8] = {0, 1, 2, 3, 4, 5, 6, 7};
            std::sort(idx, idx + 8, [&](int a, int b) { return px[a] < px[b] || (px[a] == px[b] && py[a] < py[b]); });
            int hull[16];
            int k = 0;
            for (int i = 0; i < 8; ++i)  // lower chain
            {
                while (k >= 2 && cross(px[hull[k - 2]], py[hull[k - 2]], px[hull[k - 1]], py[hull[k - 1]], px[idx[i]],
                                       py[idx[i]]) <= 0.0)
                    --k;
                hull[k++] = idx[i];
            }
            for (int i = 6, lo = k + 1; i >= 0; --i)  // upper chain
            {
                while (k >= lo && cross(px[hull[k - 2]], py[hull[k - 2]], px[hull[k - 1]], py[hull[k - 1]], px[idx[i]],
                                        py[idx[i]]) <= 0.0)
                    --k;
                hull[k++] = idx[i];
            }
            const int nv = k - 1;  // the last point repeats the first
            for (int e = 0; e < nv; ++e)
            {
                const int a = hull[e], b = hull[e + 1];
                const double ex = px[b] - px[a], ey = py[b] - py[a];
                const double len = std::hypot(ex, ey);
                if (!(len > 0.0))
                    continue;
                const double ux = ey / len, uy = -ex / len;  // outward normal of a counter-clockwise edge
                double lo = 0.0, hi = 0.0;
                for (int v = 0; v < nv; ++v)
                {
                    const double p = ux * px[hull[v]] + uy * py[hull[v]];
                    lo = v == 0 ? p : std::min(lo, p);
                    hi = v == 0 ? p : std::max(hi, p);
                }
                nx[m] = ux, ny[m] = uy, hmin[m] = lo, hmax[m] = hi;
                ++m;
            }
            built = true;
        };

        for (int iy = iy0; iy <= iy1; ++iy)
            for (int ix = ix0; ix <= ix1; ++ix)
            {
                if (!g.occupied(ix, iy))
                    continue;
                // Separating axes: the cell's x and y (the hull's bounding box), then the hull's edge normals.
                if (maxx + d <= ix + EPS || minx - d >= ix + 1 - EPS || maxy + d <= iy + EPS || miny - d >= iy + 1 - EPS)
                    continue;
                if (!built)
                    build();
                bool separated = false;
                for (int e = 0; e < m && !separated; ++e)
                {
                    const double pc = nx[e] * (ix + 0.5) + ny[e] * (iy + 0.5);
                    const double half = 0.5 * (std::abs(nx[e]) + std::abs(ny[e]));
                    separated = hmax[e] + d <= pc - half + EPS || hmin[e] - d >= pc + half - EPS;
                }
                if (!separated)
                    return false;
            }
        return true;
    }

    bool FootprintMotionValidator::sweepFree(double x1, double y1, double yaw1, double dx, double dy, double dyaw,
                                             unsigned int steps, unsigned int *firstBlocked) const
    {
        if (firstBlocked != nullptr)
            *firstBlocked = 0;
        if (!std::isfinite(x1) || !std::isfinite(y1) || !std::isfinite(yaw1) || !std::isfinite(dx) ||
            !std::isfinite(dy) || !std::isfinite(dyaw))
            return false;
        const unsigned int n = std::max(1u, steps);
        const auto &g = world_->grid;
        const double inv = 1.0 / g.resolution();
        const double cx1 = (x1 - g.originX()) * inv, cy1 = (y1 - g.originY()) * inv;
        const double cdx = dx * inv, cdy = dy * inv;
        const double phi = std::abs(dyaw) / n;
        const std::size_t nw = wheels_.size();
        // Corners (cell units) at the start and the end of the current step, 4 per wheel.
        std::vector<double> buf(16 * nw);
        double *ax = buf.data(), *ay = ax + 4 * nw, *bx = ay + 4 * nw, *by = bx + 4 * nw;
        auto cornersAt = [&](double t, double *px, double *py) {
            const double yaw = yaw1 + t * dyaw;
            const double c = std::cos(yaw), s = std::sin(yaw);
            for (std::size_t w = 0; w < nw; ++w)
                wheelCorners(cx1 + t * cdx, cy1 + t * cdy, c, s, wheels_[w], px + 4 * w, py + 4 * w);
        };
        cornersAt(0.0, ax, ay);
        for (unsigned int i = 1; i <= n; ++i)
        {
            cornersAt(i == n ? 1.0 : static_cast<double>(i) / n, bx, by);
            for (std::size_t w = 0; w < nw; ++w)
            {
                double hx[8], hy[8];
                std::copy(ax + 4 * w, ax + 4 * w + 4, hx);
                std::copy(bx + 4 * w, bx + 4 * w + 4, hx + 4);
                std::copy(ay + 4 * w, ay + 4 * w + 4, hy);
                std::copy(by + 4 * w, by + 4 * w + 4, hy + 4);
                const double delta = wheels_[w].radius * phi * phi / 8.0;
                if (!hullFree(hx, hy, delta))
                {
                    if (firstBlocked != nullptr)
                        *firstBlocked = i - 1;
                    return false;
                }
            }
            std::swap(ax, bx);
            std::swap(ay, by);
        }
        return true;
    }

    bool FootprintMotionValidator::checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const
    {
        if (!si_->isValid(s2))
        {
            ++invalid_;
            return false;
        }
        double x1, y1, t1, x2, y2, t2;
        LatticeFrame::readSE2(s1, x1, y1, t1);
        LatticeFrame::readSE2(s2, x2, y2, t2);
        if (!sweepFree(x1, y1, t1, x2 - x1, y2 - y1, so2Travel(t1, t2), stepCount(s1, s2)))
        {
            ++invalid_;
            return false;
        }
        ++valid_;
        return true;
    }

    bool FootprintMotionValidator::checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                                               std::pair<ompl::base::State *, double> &lastValid) const
    {
        double x1, y1, t1, x2, y2, t2;
        LatticeFrame::readSE2(s1, x1, y1, t1);
        LatticeFrame::readSE2(s2, x2, y2, t2);
        const unsigned int n = stepCount(s1, s2);
        unsigned int blocked = 0;
        bool ok = sweepFree(x1, y1, t1, x2 - x1, y2 - y1, so2Travel(t1, t2), n, &blocked);
        if (ok && !si_->isValid(s2))
        {
            ok = false;
            blocked = n - 1;  // the last step's start lies in a free sweep
        }
        if (ok)
        {
            ++valid_;
            return true;
        }
        const double tv = static_cast<double>(blocked) / n;
        if (lastValid.first != nullptr)
            si_->getStateSpace()->interpolate(s1, s2, tv, lastValid.first);
        lastValid.second = tv;
        ++invalid_;
        return false;
    }
}  // namespace avin::planning
