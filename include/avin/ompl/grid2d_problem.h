#pragma once
// The 2D grid world as an OMPL problem: ompl::base::RealVectorStateSpace(2) over the map bounds, a
// state is valid when the cell containing it is free, and a straight motion is valid when every
// cell it passes through is free (exactly, by walking the cells; no sampling resolution).
#include <memory>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "avin/grid/occupancy_grid.h"
#include "avin/ompl/lattice_frame.h"

namespace avin::planning
{
    using GridPtr = std::shared_ptr<const grid::OccupancyGrid>;

    /** A state (x, y) [m] is valid when it is inside the map and its cell is free. */
    class GridValidityChecker : public ompl::base::StateValidityChecker
    {
    public:
        GridValidityChecker(const ompl::base::SpaceInformationPtr &si, GridPtr grid);
        bool isValid(const ompl::base::State *state) const override;
        const GridPtr &grid() const
        {
            return grid_;
        }

    private:
        GridPtr grid_;
        LatticeFrame frame_;
    };

    /** A segment is valid when the cells it passes through are free. Without corner cutting (the
     *  default, as search::Grid2DEnvironment) a segment through a cell corner also needs the two
     *  cells beside the corner free; with corner cutting, cells only touched at a point (or along an
     *  edge) do not count. Both within 1e-9 cells, so cell-centre motions are classified robustly. */
    class GridMotionValidator : public ompl::base::MotionValidator
    {
    public:
        GridMotionValidator(const ompl::base::SpaceInformationPtr &si, GridPtr grid, bool allowCornerCutting = false);
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2) const override;
        bool checkMotion(const ompl::base::State *s1, const ompl::base::State *s2,
                         std::pair<ompl::base::State *, double> &lastValid) const override;

        void setAllowCornerCutting(bool allow)
        {
            allowCornerCutting_ = allow;
        }
        bool getAllowCornerCutting() const
        {
            return allowCornerCutting_;
        }
        /** The segment (x0, y0) -> (x1, y1) [m] (no end-state checks). */
        bool segmentFree(double x0, double y0, double x1, double y1) const;

    private:
        GridPtr grid_;
        LatticeFrame frame_;
        bool allowCornerCutting_;
    };

    /** Builds the RealVectorStateSpace(2), SpaceInformation, validity checker and motion validator. */
    class Grid2DProblem
    {
    public:
        /** @param resolution planning cell size [m], 0 = the map's; a finer map is resampled
         *  conservatively. @throws avin::InputError if the map is coarser than @p resolution. */
        explicit Grid2DProblem(const grid::OccupancyGrid &map, double resolution = 0.0,
                               bool allowCornerCutting = false);

        const ompl::base::SpaceInformationPtr &spaceInformation() const
        {
            return si_;
        }
        const std::shared_ptr<ompl::base::RealVectorStateSpace> &stateSpace() const
        {
            return space_;
        }
        const GridPtr &grid() const
        {
            return grid_;
        }
        const LatticeFrame &frame() const
        {
            return frame_;
        }
        const std::shared_ptr<GridMotionValidator> &motionValidator() const
        {
            return validator_;
        }
        /** A state at (x, y) [m]. */
        ompl::base::ScopedState<ompl::base::RealVectorStateSpace> state(double x, double y) const;
        /** The state at the centre of cell (ix, iy). */
        ompl::base::ScopedState<ompl::base::RealVectorStateSpace> cellState(int ix, int iy) const;

    private:
        GridPtr grid_;
        LatticeFrame frame_;
        std::shared_ptr<ompl::base::RealVectorStateSpace> space_;
        ompl::base::SpaceInformationPtr si_;
        std::shared_ptr<GridMotionValidator> validator_;
    };
}  // namespace avin::planning
