#pragma once
// FCL footprint checking: the robot's wheel contact boxes against boxes merged from the occupied
// cells of the map. This is the reference checker of the OMPL layer; the lattice planners use the
// rasterised footprint of the search layer for speed, and the tests check that both agree.
#include <memory>
#include <vector>

#include <ompl/base/StateValidityChecker.h>

#include "avin/grid/occupancy_grid.h"
#include "avin/ompl/footprint_world.h"

namespace avin::planning
{
    /** A rectangle of cells [x0, x0 + w) x [y0, y0 + h). */
    struct CellRect
    {
        int x0{0};
        int y0{0};
        int w{0};
        int h{0};
        bool operator==(const CellRect &o) const
        {
            return x0 == o.x0 && y0 == o.y0 && w == o.w && h == o.h;
        }
    };

    /** Disjoint rectangles that exactly cover the occupied cells of @p grid: runs of occupied cells
     *  per row, then runs with the same columns in consecutive rows merged vertically. */
    std::vector<CellRect> mergeOccupiedCells(const grid::OccupancyGrid &grid);

    /** State validity for ompl::base::SE2StateSpace states: a pose is valid when it lies inside the
     *  state space bounds, every wheel box lies inside the map, and no wheel box shares an area with
     *  an occupied cell (boxes that only touch a cell are free, as in grid::Footprint::coveredCells).
     *
     *  The obstacle boxes are built once, into an fcl::DynamicAABBTreeCollisionManager; queries use
     *  per-call FCL objects only, so isValid() and clearance() are thread-safe. */
    class FootprintValidityChecker : public ompl::base::StateValidityChecker
    {
    public:
        FootprintValidityChecker(const ompl::base::SpaceInformationPtr &si, FootprintWorldPtr world);
        ~FootprintValidityChecker() override;

        bool isValid(const ompl::base::State *state) const override;
        /** Distance [m] from the wheel boxes to the nearest occupied cell or the map border
         *  (fcl::distance); 0 for an invalid state. */
        double clearance(const ompl::base::State *state) const override;

        /** isValid for a metric pose (no state space bounds check). */
        bool isValidPose(double x, double y, double yaw) const;
        /** clearance for a metric pose. */
        double clearancePose(double x, double y, double yaw) const;

        const FootprintWorldPtr &world() const
        {
            return world_;
        }
        /** Number of obstacle boxes in the FCL collision manager. */
        std::size_t obstacleBoxCount() const;

    private:
        struct Impl;
        FootprintWorldPtr world_;
        std::unique_ptr<Impl> impl_;
    };
}  // namespace avin::planning
