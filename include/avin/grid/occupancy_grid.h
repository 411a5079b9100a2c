#pragma once
// OccupancyGrid: a 2D map of free/occupied cells with a metric frame.
//
// Convention (ROS map_server): cell (ix, iy), ix = column, iy = row counted from the bottom; the
// origin is the world pose of the lower-left corner of cell (0, 0); the centre of cell (ix, iy) is
// origin + (ix + 0.5, iy + 0.5) * resolution. Unknown cells of a map file are loaded as occupied
// (conservative planning).
#include <cstdint>
#include <string>
#include <vector>

namespace avin::grid
{
    class OccupancyGrid
    {
    public:
        static constexpr std::uint8_t FREE = 0;
        static constexpr std::uint8_t OCCUPIED = 1;
        /** Largest side accepted anywhere (guards against hostile headers): 65536 cells. */
        static constexpr int MAX_SIDE = 1 << 16;

        OccupancyGrid() = default;
        /** A width x height grid, all cells @p fill. Throws avin::InputError on bad sizes. */
        OccupancyGrid(int width, int height, double resolution = 1.0, double originX = 0.0,
                      double originY = 0.0, std::uint8_t fill = FREE);

        int width() const
        {
            return width_;
        }
        int height() const
        {
            return height_;
        }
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
        void setFrame(double resolution, double originX, double originY);

        bool inBounds(int ix, int iy) const
        {
            return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
        }
        /** Occupied, or outside the map (outside counts as obstacle everywhere in the library). */
        bool occupied(int ix, int iy) const
        {
            return !inBounds(ix, iy) || cells_[index(ix, iy)] != FREE;
        }
        bool isFree(int ix, int iy) const
        {
            return !occupied(ix, iy);
        }
        void set(int ix, int iy, bool occupiedCell)
        {
            cells_[index(ix, iy)] = occupiedCell ? OCCUPIED : FREE;
        }
        std::size_t index(int ix, int iy) const
        {
            return static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(ix);
        }
        /** Row-major, row 0 = bottom row; 0 = free, 1 = occupied. */
        const std::vector<std::uint8_t> &data() const
        {
            return cells_;
        }
        std::vector<std::uint8_t> &data()
        {
            return cells_;
        }
        std::size_t countOccupied() const;

        /** World coordinates of the centre of a cell. */
        void cellCenter(int ix, int iy, double &x, double &y) const
        {
            x = originX_ + (ix + 0.5) * resolution_;
            y = originY_ + (iy + 0.5) * resolution_;
        }
        /** Cell that contains world point (x, y) (may be out of bounds). */
        void worldToCell(double x, double y, int &ix, int &iy) const;

        /** Conservative resampling to a coarser resolution: a coarse cell is occupied if any fine
         *  cell it overlaps is occupied (or lies outside the map). */
        OccupancyGrid resampled(double newResolution) const;

        /** Sub-grid [x0, x0+w) x [y0, y0+h); cells outside this grid become occupied. */
        OccupancyGrid crop(int x0, int y0, int w, int h) const;

        bool operator==(const OccupancyGrid &o) const;

        /** ASCII art, top row first: '#' occupied, '.' free. For tests and debugging. */
        std::string toAscii() const;
        /** Inverse of toAscii (rows top first; '#','@','O','T','W' occupied; others free). */
        static OccupancyGrid fromAscii(const std::string &art, double resolution = 1.0);

    private:
        int width_{0};
        int height_{0};
        double resolution_{1.0};
        double originX_{0.0};
        double originY_{0.0};
        std::vector<std::uint8_t> cells_;
    };
}  // namespace avin::grid
