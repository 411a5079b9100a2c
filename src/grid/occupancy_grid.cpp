#include "avin/grid/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "avin/grid/error.h"

namespace avin::grid
{
    OccupancyGrid::OccupancyGrid(int width, int height, double resolution, double originX, double originY,
                                 std::uint8_t fill)
    {
        if (width <= 0 || height <= 0 || width > MAX_SIDE || height > MAX_SIDE)
            throw InputError("OccupancyGrid: size " + std::to_string(width) + "x" + std::to_string(height) +
                             " is outside 1.." + std::to_string(MAX_SIDE));
        width_ = width;
        height_ = height;
        setFrame(resolution, originX, originY);
        cells_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill ? OCCUPIED : FREE);
    }

    void OccupancyGrid::setFrame(double resolution, double originX, double originY)
    {
        if (!std::isfinite(resolution) || resolution <= 0.0)
            throw InputError("OccupancyGrid: resolution must be a positive finite number, got " +
                             std::to_string(resolution));
        if (!std::isfinite(originX) || !std::isfinite(originY))
            throw InputError("OccupancyGrid: origin must be finite");
        resolution_ = resolution;
        originX_ = originX;
        originY_ = originY;
    }

    std::size_t OccupancyGrid::countOccupied() const
    {
        return static_cast<std::size_t>(std::count_if(cells_.begin(), cells_.end(), [](std::uint8_t c) { return c != FREE; }));
    }

    void OccupancyGrid::worldToCell(double x, double y, int &ix, int &iy) const
    {
        const double fx = std::floor((x - originX_) / resolution_);
        const double fy = std::floor((y - originY_) / resolution_);
        // Clamp to a range far outside any map so the int conversion is defined.
        ix = static_cast<int>(std::clamp(fx, -1.0e9, 1.0e9));
        iy = static_cast<int>(std::clamp(fy, -1.0e9, 1.0e9));
    }

    OccupancyGrid OccupancyGrid::resampled(double newResolution) const
    {
        if (!std::isfinite(newResolution) || newResolution < resolution_)
            throw InputError("OccupancyGrid::resampled: new resolution " + std::to_string(newResolution) +
                             " must be finite and >= the current " + std::to_string(resolution_));
        const double ratio = newResolution / resolution_;
        const int w = static_cast<int>(std::ceil(width_ / ratio - 1e-9));
        const int h = static_cast<int>(std::ceil(height_ / ratio - 1e-9));
        OccupancyGrid out(w, h, newResolution, originX_, originY_, FREE);
        for (int cy = 0; cy < h; ++cy)
            for (int cx = 0; cx < w; ++cx)
            {
                // Fine cells overlapping [cx*ratio, (cx+1)*ratio) (shrunk by a hair so touching edges do not count).
                const int fx0 = static_cast<int>(std::floor(cx * ratio + 1e-9));
                const int fx1 = static_cast<int>(std::ceil((cx + 1) * ratio - 1e-9));
                const int fy0 = static_cast<int>(std::floor(cy * ratio + 1e-9));
                const int fy1 = static_cast<int>(std::ceil((cy + 1) * ratio - 1e-9));
                bool occ = false;
                for (int fy = fy0; fy < fy1 && !occ; ++fy)
                    for (int fx = fx0; fx < fx1 && !occ; ++fx)
                        occ = occupied(fx, fy);
                out.set(cx, cy, occ);
            }
        return out;
    }

    OccupancyGrid OccupancyGrid::crop(int x0, int y0, int w, int h) const
    {
        OccupancyGrid out(w, h, resolution_, originX_ + x0 * resolution_, originY_ + y0 * resolution_, FREE);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                out.set(x, y, occupied(x0 + x, y0 + y));
        return out;
    }

    bool OccupancyGrid::operator==(const OccupancyGrid &o) const
    {
        return width_ == o.width_ && height_ == o.height_ && resolution_ == o.resolution_ &&
               originX_ == o.originX_ && originY_ == o.originY_ && cells_ == o.cells_;
    }

    std::string OccupancyGrid::toAscii() const
    {
        std::string s;
        s.reserve(static_cast<std::size_t>(width_ + 1) * static_cast<std::size_t>(height_));
        for (int iy = height_ - 1; iy >= 0; --iy)
        {
            for (int ix = 0; ix < width_; ++ix)
                s += occupied(ix, iy) ? '#' : '.';
            s += '\n';
        }
        return s;
    }

    OccupancyGrid OccupancyGrid::fromAscii(const std::string &art, double resolution)
    {
        std::vector<std::string> rows;
        std::istringstream in(art);
        std::string line;
        while (std::getline(in, line))
        {
            if (!line.empty() && line.back() == '\r')
                line.pop_back();
            if (!line.empty())
                rows.push_back(line);
        }
        if (rows.empty())
            throw InputError("OccupancyGrid::fromAscii: empty map");
        const int w = static_cast<int>(rows.front().size());
        const int h = static_cast<int>(rows.size());
        OccupancyGrid g(w, h, resolution);
        for (int r = 0; r < h; ++r)
        {
            if (static_cast<int>(rows[r].size()) != w)
                throw InputError("OccupancyGrid::fromAscii", "row " + std::to_string(r + 1),
                                 "has " + std::to_string(rows[r].size()) + " cells, expected " + std::to_string(w));
            for (int c = 0; c < w; ++c)
            {
                const char ch = rows[r][c];
                g.set(c, h - 1 - r, ch == '#' || ch == '@' || ch == 'O' || ch == 'T' || ch == 'W');
            }
        }
        return g;
    }
}  // namespace avin::grid
