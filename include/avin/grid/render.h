#pragma once
// PNG pictures of maps, value fields, paths and footprints, for people to look at (debugging,
// reports, benchmark figures). Simple and fast rather than pretty: no anti-aliasing.
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "avin/grid/occupancy_grid.h"

namespace avin::grid
{
    /** An 8-bit RGB colour. */
    struct RGB
    {
        std::uint8_t r{0};
        std::uint8_t g{0};
        std::uint8_t b{0};

        bool operator==(const RGB &o) const
        {
            return r == o.r && g == o.g && b == o.b;
        }
        bool operator!=(const RGB &o) const
        {
            return !(*this == o);
        }
    };

    /** An RGB image; pixel (x, y) with y = 0 the TOP row (image convention). */
    class Image
    {
    public:
        /** Largest side accepted (guards against absurd scales). */
        static constexpr int MAX_SIDE = 1 << 15;
        /** Largest pixel count accepted (8192 x 8192; 192 MiB of RGB). */
        static constexpr long long MAX_PIXELS = 1LL << 26;

        Image() = default;
        /** @throws avin::Error unless 1 <= width, height <= MAX_SIDE and width * height <= MAX_PIXELS. */
        Image(int width, int height, RGB fill = {255, 255, 255});

        int width() const
        {
            return width_;
        }
        int height() const
        {
            return height_;
        }
        bool inBounds(int x, int y) const
        {
            return x >= 0 && y >= 0 && x < width_ && y < height_;
        }
        /** Sets a pixel; pixels outside the image are ignored (drawing clips). */
        void setPixel(int x, int y, RGB c)
        {
            if (!inBounds(x, y))
                return;
            std::uint8_t *p = &rgb_[offset(x, y)];
            p[0] = c.r;
            p[1] = c.g;
            p[2] = c.b;
        }
        /** Blends @p c over a pixel with opacity @p alpha in [0, 1]; outside pixels are ignored. */
        void blendPixel(int x, int y, RGB c, double alpha);
        /** The colour of a pixel; black outside the image. */
        RGB pixel(int x, int y) const
        {
            if (!inBounds(x, y))
                return RGB{};
            const std::uint8_t *p = &rgb_[offset(x, y)];
            return RGB{p[0], p[1], p[2]};
        }
        void fill(RGB c);
        /** Interleaved RGB bytes, row-major, top row first (what PNG encoders expect). */
        const std::vector<std::uint8_t> &rgb() const
        {
            return rgb_;
        }

    private:
        std::size_t offset(int x, int y) const
        {
            return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)) * 3;
        }
        int width_{0};
        int height_{0};
        std::vector<std::uint8_t> rgb_;
    };

    /** PNG file contents of @p image. @throws avin::Error if the image is empty or encoding fails. */
    std::string encodePng(const Image &image);

    /** Write @p image as a PNG, atomically (see writeFileAtomic). */
    void writePng(const Image &image, const std::string &path);

    /** A perceptually uniform, colour-blind friendly colour map (viridis-like: dark purple at 0,
     *  blue, green, yellow at 1); @p t is clamped to [0, 1] (NaN gives 0). */
    RGB colourMap(double t);

    /** A small fixed palette of distinct colours for paths (cycles; any i, also negative). */
    RGB pathColour(int i);

    /** Draws on an image of an occupancy grid. Drawing coordinates are continuous cell units: the
     *  lower-left corner of the map is (0, 0), the centre of cell (ix, iy) is (ix + 0.5, iy + 0.5),
     *  and the image's top row shows the top of the map (high iy).
     *  The image starts white; call drawMap() for the obstacles. */
    class MapRenderer
    {
    public:
        /** @param pixelsPerCell the scale; <= 0 (or NaN) chooses one automatically: an integer scale
         *  making the long side 512..1023 px for maps up to 512 cells, 1 for 512..1024 cells, and
         *  a downsampling scale < 1 giving a 1024 px long side for larger maps.
         *  The grid is copied. @throws avin::Error if the grid is empty or the image would be too large. */
        explicit MapRenderer(const OccupancyGrid &grid, double pixelsPerCell = 0.0);

        double pixelsPerCell() const
        {
            return scale_;
        }
        const Image &image() const
        {
            return image_;
        }
        Image &image()
        {
            return image_;
        }

        /** Free cells white, occupied cells dark grey. When downsampling, a pixel covering any
         *  occupied cell is occupied (thin walls stay visible). */
        void drawMap();

        /** Overlay one value per cell (row-major, bottom row first, as OccupancyGrid::data()),
         *  coloured with colourMap() and blended with opacity @p alpha. NaN or infinite values are
         *  "no value" and leave the pixel as it is. The colour range is [minValue, maxValue]; a NaN
         *  bound is taken from the finite values.
         *  @throws avin::Error if values.size() != width * height. */
        void drawHeatMap(const std::vector<double> &values, double alpha = 0.7,
                         double minValue = std::numeric_limits<double>::quiet_NaN(),
                         double maxValue = std::numeric_limits<double>::quiet_NaN());

        /** A polyline through @p points (cell units), @p widthPx pixels wide. Segments with a
         *  non-finite point are skipped; a single point draws a dot. */
        void drawPath(const std::vector<std::pair<double, double>> &points, RGB colour, double widthPx = 2.0);

        /** The closed outline of a polygon (cell units), e.g. a robot footprint. */
        void drawPolygon(const std::vector<std::pair<double, double>> &points, RGB colour, double widthPx = 1.0);

        /** A filled disc with a thin black rim at (x, y) (cell units), e.g. start and goal. */
        void drawMarker(double x, double y, RGB colour, double radiusPx = 5.0);

        /** Cell units -> continuous image coordinates (pixel (px, py) spans [px, px + 1)). */
        void toPixel(double x, double y, double &px, double &py) const
        {
            px = x * scale_;
            py = (gridHeight_ - y) * scale_;
        }

        /** writePng(image(), path). */
        void writePng(const std::string &path) const;

    private:
        /** Pixels within @p halfWidth of segment a-b (image coordinates) get @p colour. */
        void drawSegment(double ax, double ay, double bx, double by, RGB colour, double halfWidth);

        OccupancyGrid grid_;
        int gridWidth_{0};
        int gridHeight_{0};
        double scale_{1.0};
        Image image_;
    };
}  // namespace avin::grid
