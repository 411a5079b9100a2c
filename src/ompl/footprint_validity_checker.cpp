#include "avin/ompl/footprint_validity_checker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <ompl/base/SpaceInformation.h>

#include "avin/grid/error.h"

namespace avin::planning
{
    std::vector<CellRect> mergeOccupiedCells(const grid::OccupancyGrid &grid)
    {
        std::vector<CellRect> out;
        // Rectangles that reached the previous row, keyed by their column range [x0, x1).
        std::map<std::pair<int, int>, std::size_t> open, next;
        for (int iy = 0; iy < grid.height(); ++iy)
        {
            next.clear();
            int ix = 0;
            while (ix < grid.width())
            {
                if (!grid.occupied(ix, iy))
                {
                    ++ix;
                    continue;
                }
                const int x0 = ix;
                while (ix < grid.width() && grid.occupied(ix, iy))
                    ++ix;
                const std::pair<int, int> key{x0, ix};
                const auto it = open.find(key);
                if (it != open.end())
                {
                    ++out[it->second].h;  // same columns as a rectangle ending in the row below: extend it
                    next.emplace(key, it->second);
                }
                else
                {
                    out.push_back(CellRect{x0, iy, ix - x0, 1});
                    next.emplace(key, out.size() - 1);
                }
            }
            open.swap(next);
        }
        return out;
    }

    namespace
    {
        // Wheel boxes are shrunk by this much [m] on every side: a box that only touches a cell is
        // free, as in the raster (grid::boxOverlapsCell), instead of FCL's touching = contact.
        constexpr double TOUCH_MARGIN = 1e-9;
        // Height of all boxes: the problem is planar, boxes overlap fully along z.
        constexpr double BOX_HEIGHT = 1.0;

        struct Wheel
        {
            double x, y, yaw, hx, hy;  // robot frame, shrunk half extents
            std::shared_ptr<fcl::CollisionGeometryd> geometry;
            fcl::Transform3d offset;
        };
    }  // namespace

    struct FootprintValidityChecker::Impl
    {
        std::vector<Wheel> wheels;
        std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
        fcl::DynamicAABBTreeCollisionManagerd manager;
        double minX{0}, maxX{0}, minY{0}, maxY{0};

        fcl::Transform3d base(double x, double y, double yaw) const
        {
            fcl::Transform3d t = fcl::Transform3d::Identity();
            t.translation() = fcl::Vector3d(x, y, 0.0);
            t.linear() = fcl::AngleAxisd(yaw, fcl::Vector3d::UnitZ()).toRotationMatrix();
            return t;
        }

        /** Every wheel box corner inside the map rectangle (outside the map counts as obstacle). */
        bool insideMap(double x, double y, double yaw) const
        {
            return borderDistance(x, y, yaw) >= 0.0;
        }

        /** Smallest signed distance of a wheel box corner to the map border (negative: outside). For a
         *  convex box inside a rectangle this is the box's distance to the outside. */
        double borderDistance(double x, double y, double yaw) const
        {
            const double c = std::cos(yaw), s = std::sin(yaw);
            double d = std::numeric_limits<double>::infinity();
            for (const auto &w : wheels)
            {
                const double bx = x + c * w.x - s * w.y, by = y + s * w.x + c * w.y;
                const double cw = std::cos(yaw + w.yaw), sw = std::sin(yaw + w.yaw);
                // Extents of the rotated box along world x and y.
                const double ex = std::abs(cw) * w.hx + std::abs(sw) * w.hy;
                const double ey = std::abs(sw) * w.hx + std::abs(cw) * w.hy;
                d = std::min({d, bx - ex - minX, maxX - (bx + ex), by - ey - minY, maxY - (by + ey)});
            }
            return d;
        }

        bool collisionFree(double x, double y, double yaw) const
        {
            const fcl::Transform3d b = base(x, y, yaw);
            for (const auto &w : wheels)
            {
                // A per-call object: queries never mutate shared FCL state (thread-safe).
                fcl::CollisionObjectd wheel(w.geometry, b * w.offset);
                fcl::DefaultCollisionData<double> data;
                manager.collide(&wheel, &data, fcl::DefaultCollisionFunction<double>);
                if (data.result.isCollision())
                    return false;
            }
            return true;
        }

        double obstacleDistance(double x, double y, double yaw) const
        {
            if (obstacles.empty())
                return std::numeric_limits<double>::infinity();
            const fcl::Transform3d b = base(x, y, yaw);
            double d = std::numeric_limits<double>::infinity();
            for (const auto &w : wheels)
            {
                fcl::CollisionObjectd wheel(w.geometry, b * w.offset);
                fcl::DefaultDistanceData<double> data;
                manager.distance(&wheel, &data, fcl::DefaultDistanceFunction<double>);
                d = std::min(d, data.result.min_distance);
            }
            return d;
        }
    };

    FootprintValidityChecker::FootprintValidityChecker(const ompl::base::SpaceInformationPtr &si,
                                                       FootprintWorldPtr world)
      : ompl::base::StateValidityChecker(si), world_(std::move(world)), impl_(std::make_unique<Impl>())
    {
        if (!world_)
            throw Error("FootprintValidityChecker: no world");
        specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
        const auto &g = world_->grid;
        const double res = g.resolution();
        impl_->minX = world_->frame.minX();
        impl_->maxX = world_->frame.maxX();
        impl_->minY = world_->frame.minY();
        impl_->maxY = world_->frame.maxY();
        for (const auto &wb : world_->footprint.wheels())
        {
            Wheel w;
            w.x = wb.x;
            w.y = wb.y;
            w.yaw = wb.yaw;
            w.hx = std::max(0.5 * wb.length - TOUCH_MARGIN, 0.25 * wb.length);
            w.hy = std::max(0.5 * wb.width - TOUCH_MARGIN, 0.25 * wb.width);
            w.geometry = std::make_shared<fcl::Boxd>(2.0 * w.hx, 2.0 * w.hy, BOX_HEIGHT);
            w.offset = fcl::Transform3d::Identity();
            w.offset.translation() = fcl::Vector3d(wb.x, wb.y, 0.0);
            w.offset.linear() = fcl::AngleAxisd(wb.yaw, fcl::Vector3d::UnitZ()).toRotationMatrix();
            impl_->wheels.push_back(std::move(w));
        }
        std::vector<fcl::CollisionObjectd *> ptrs;
        for (const auto &r : mergeOccupiedCells(g))
        {
            auto box = std::make_shared<fcl::Boxd>(r.w * res, r.h * res, BOX_HEIGHT);
            fcl::Transform3d tf = fcl::Transform3d::Identity();
            tf.translation() =
                fcl::Vector3d(g.originX() + (r.x0 + 0.5 * r.w) * res, g.originY() + (r.y0 + 0.5 * r.h) * res, 0.0);
            impl_->obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(box, tf));
            ptrs.push_back(impl_->obstacles.back().get());
        }
        impl_->manager.registerObjects(ptrs);
        impl_->manager.setup();
    }

    FootprintValidityChecker::~FootprintValidityChecker() = default;

    std::size_t FootprintValidityChecker::obstacleBoxCount() const
    {
        return impl_->obstacles.size();
    }

    bool FootprintValidityChecker::isValidPose(double x, double y, double yaw) const
    {
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw))
            return false;
        return impl_->insideMap(x, y, yaw) && impl_->collisionFree(x, y, yaw);
    }

    bool FootprintValidityChecker::isValid(const ompl::base::State *state) const
    {
        if (!si_->satisfiesBounds(state))
            return false;
        double x, y, yaw;
        LatticeFrame::readSE2(state, x, y, yaw);
        return isValidPose(x, y, yaw);
    }

    double FootprintValidityChecker::clearancePose(double x, double y, double yaw) const
    {
        if (!isValidPose(x, y, yaw))
            return 0.0;
        return std::max(0.0, std::min(impl_->borderDistance(x, y, yaw), impl_->obstacleDistance(x, y, yaw)));
    }

    double FootprintValidityChecker::clearance(const ompl::base::State *state) const
    {
        if (!si_->satisfiesBounds(state))
            return 0.0;
        double x, y, yaw;
        LatticeFrame::readSE2(state, x, y, yaw);
        return clearancePose(x, y, yaw);
    }
}  // namespace avin::planning
