#pragma once
// Robot footprints as wheel contact boxes, and their rasterisation onto a grid.
//
// The paper's robot (Centauro) touches the ground with four small wheel contacts; a pose collides
// when a cell under a wheel is occupied. A Footprint is a list of boxes in the robot frame (metres,
// radians); rasterising it at a pose gives the set of grid cells the boxes overlap.
#include <string>
#include <utility>
#include <vector>

namespace avin::grid
{
    /** One contact box in the robot frame: centre (x, y) [m], orientation yaw [rad], extents [m]. */
    struct WheelBox
    {
        double x{0.0};
        double y{0.0};
        double yaw{0.0};
        double length{0.03};  ///< along the box's own x axis
        double width{0.03};   ///< along the box's own y axis
    };

    /** Integer cell offset relative to the cell that holds the robot's base centre. */
    struct CellOffset
    {
        int dx{0};
        int dy{0};
        bool operator==(const CellOffset &o) const
        {
            return dx == o.dx && dy == o.dy;
        }
        bool operator<(const CellOffset &o) const
        {
            return dy < o.dy || (dy == o.dy && dx < o.dx);
        }
    };

    class Footprint
    {
    public:
        Footprint() = default;
        Footprint(std::string name, std::vector<WheelBox> wheels);

        /** The paper's Centauro: wheels at (+-0.4 m, +-0.4 m), 0.03 m x 0.03 m contacts. */
        static Footprint centauro();
        /** Reads a footprint YAML (see maps/centauro.yaml). Throws avin::InputError naming file and field. */
        static Footprint loadYaml(const std::string &path);
        /** Writes the YAML form (atomically). */
        void saveYaml(const std::string &path) const;

        const std::string &name() const
        {
            return name_;
        }
        const std::vector<WheelBox> &wheels() const
        {
            return wheels_;
        }
        /** Largest distance of a wheel centre from the base centre [m]: the lever arm of a turn. */
        double wheelRadius() const;
        /** Largest distance of any box corner from the base centre [m]. */
        double reach() const;

        /** Corners (world frame, metres) of every box for the base at (x, y, theta); 4 per box. */
        std::vector<std::pair<double, double>> corners(double x, double y, double theta) const;

        /** Cells (absolute ix, iy, in cell units with the grid origin at 0) overlapped by any box with
         *  the base centre at (cx, cy) in continuous cell coordinates and heading theta.
         *  Overlap means a shared area: boxes that only touch a cell's edge do not count. */
        std::vector<CellOffset> coveredCells(double cx, double cy, double theta, double resolution) const;

    private:
        std::string name_{"footprint"};
        std::vector<WheelBox> wheels_;
    };

    /** True when a box (centre cx, cy, half extents hx, hy, rotated by yaw; cell units) and the unit cell
     *  [ix, ix+1) x [iy, iy+1) share an area (separating-axis test). */
    bool boxOverlapsCell(double cx, double cy, double hx, double hy, double yaw, int ix, int iy);
}  // namespace avin::grid
