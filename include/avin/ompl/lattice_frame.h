#pragma once
// The one place where the OMPL layer converts between metric SE(2) poses (metres, radians; what
// OMPL states hold) and the search layer's lattice (cells, heading indices).
//
// Cell (ix, iy) has its centre at origin + (ix + 0.5, iy + 0.5) * resolution; heading k is the yaw
// k * 2 pi / numHeadings, counter-clockwise from +x. OMPL's SO(2) keeps yaw in [-pi, pi), so the
// lattice yaw of heading k >= numHeadings / 2 is written as k * 2 pi / numHeadings - 2 pi.
#include <cmath>

#include "avin/grid/occupancy_grid.h"

namespace ompl
{
    namespace base
    {
        class State;
    }
}  // namespace ompl

namespace avin::planning
{
    /** A lattice pose: base cell and heading index. */
    struct LatticePose
    {
        int ix{0};
        int iy{0};
        int heading{0};
        bool operator==(const LatticePose &o) const
        {
            return ix == o.ix && iy == o.iy && heading == o.heading;
        }
        bool operator!=(const LatticePose &o) const
        {
            return !(*this == o);
        }
    };

    /** Metric frame of a lattice over a grid: conversions cells <-> metres and heading <-> yaw. */
    class LatticeFrame
    {
    public:
        LatticeFrame() = default;
        /** @param numHeadings headings of the lattice (>= 1; 1 for a purely 2D grid). */
        LatticeFrame(double resolution, double originX, double originY, int width, int height, int numHeadings);
        /** The frame of @p grid (its resolution, origin and size). */
        static LatticeFrame fromGrid(const grid::OccupancyGrid &grid, int numHeadings);

        double resolution() const
        {
            return resolution_;
        }
        double originX() const
        {
            return originX_;
        }
        double originY() const
        {
            return originY_;
        }
        int width() const
        {
            return width_;
        }
        int height() const
        {
            return height_;
        }
        int numHeadings() const
        {
            return numHeadings_;
        }
        /** Map bounds [m]: [minX, maxX] x [minY, maxY]. */
        double minX() const
        {
            return originX_;
        }
        double maxX() const
        {
            return originX_ + width_ * resolution_;
        }
        double minY() const
        {
            return originY_;
        }
        double maxY() const
        {
            return originY_ + height_ * resolution_;
        }
        bool inBounds(int ix, int iy) const
        {
            return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
        }

        /** Lattice cost (cells) -> metres. */
        double toMetres(double cells) const
        {
            return cells * resolution_;
        }
        /** Metres -> cells. */
        double toCells(double metres) const
        {
            return metres / resolution_;
        }
        /** World point -> continuous cell coordinates (the map's lower-left corner is (0, 0)). */
        void toCellCoords(double x, double y, double &cx, double &cy) const
        {
            cx = (x - originX_) / resolution_;
            cy = (y - originY_) / resolution_;
        }
        /** Cell that contains the world point (may be out of bounds; clamped far outside any map). */
        void cellOf(double x, double y, int &ix, int &iy) const;
        /** World coordinates of the centre of cell (ix, iy). */
        void cellCenter(int ix, int iy, double &x, double &y) const
        {
            x = originX_ + (ix + 0.5) * resolution_;
            y = originY_ + (iy + 0.5) * resolution_;
        }

        /** Angle between two headings [rad]. */
        double headingStep() const
        {
            return 2.0 * M_PI / numHeadings_;
        }
        /** Yaw of heading @p k (any integer, taken modulo numHeadings) in OMPL's range [-pi, pi). */
        double headingYaw(int k) const;
        /** Heading index nearest to @p yaw (any real angle). */
        int nearestHeading(double yaw) const;
        /** Heading index taken modulo numHeadings into [0, numHeadings). */
        int wrapHeading(int k) const
        {
            const int m = k % numHeadings_;
            return m < 0 ? m + numHeadings_ : m;
        }

        /** The nearest lattice pose: the cell containing (x, y) and the nearest heading. */
        LatticePose nearestPose(double x, double y, double yaw) const;
        /** World pose (x, y, yaw in [-pi, pi)) of a lattice pose. */
        void poseOf(const LatticePose &p, double &x, double &y, double &yaw) const;

        /** Reads an SE2StateSpace state. */
        static void readSE2(const ompl::base::State *state, double &x, double &y, double &yaw);
        /** Writes an SE2StateSpace state (yaw normalised to [-pi, pi)). */
        static void writeSE2(ompl::base::State *state, double x, double y, double yaw);
        /** Writes the lattice pose @p p into an SE2StateSpace state. */
        void toState(const LatticePose &p, ompl::base::State *state) const;
        /** Nearest lattice pose of an SE2StateSpace state. */
        LatticePose nearestPose(const ompl::base::State *state) const;

        /** Yaw normalised to [-pi, pi). */
        static double normalizeYaw(double yaw);

    private:
        double resolution_{1.0};
        double originX_{0.0};
        double originY_{0.0};
        int width_{0};
        int height_{0};
        int numHeadings_{16};
    };
}  // namespace avin::planning
