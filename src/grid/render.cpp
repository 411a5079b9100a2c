#include "avin/grid/render.h"

#include <algorithm>
#include <cmath>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"

// stb_image_write, compiled privately into this file (static functions), memory output only.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace avin::grid
{
    namespace
    {
        const RGB FREE_COLOUR{255, 255, 255};
        const RGB OCCUPIED_COLOUR{64, 64, 64};
        const RGB RIM_COLOUR{0, 0, 0};

        /** A pixel index for a coordinate that may be huge or negative (clamped first so the
         *  conversion to int is defined). */
        int clampToInt(double v, int lo, int hi)
        {
            if (!(v >= lo))
                return lo;
            if (v >= hi)
                return hi;
            return static_cast<int>(v);
        }

        std::uint8_t lerp(std::uint8_t a, std::uint8_t b, double t)
        {
            return static_cast<std::uint8_t>(std::lround(a + (static_cast<double>(b) - a) * t));
        }
    }  // namespace

    // ------------------------------------------------------------------------------------------
    // Image

    Image::Image(int width, int height, RGB fill)
    {
        if (width < 1 || height < 1 || width > MAX_SIDE || height > MAX_SIDE ||
            static_cast<long long>(width) * height > MAX_PIXELS)
            throw Error("Image: size " + std::to_string(width) + " x " + std::to_string(height) +
                        " is outside 1.." + std::to_string(MAX_SIDE) + " per side or above " +
                        std::to_string(MAX_PIXELS) + " pixels");
        width_ = width;
        height_ = height;
        rgb_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
        this->fill(fill);
    }

    void Image::fill(RGB c)
    {
        for (std::size_t i = 0; i < rgb_.size(); i += 3)
        {
            rgb_[i] = c.r;
            rgb_[i + 1] = c.g;
            rgb_[i + 2] = c.b;
        }
    }

    void Image::blendPixel(int x, int y, RGB c, double alpha)
    {
        if (!inBounds(x, y))
            return;
        const double a = alpha >= 1.0 ? 1.0 : (alpha > 0.0 ? alpha : 0.0);  // NaN -> 0
        std::uint8_t *p = &rgb_[offset(x, y)];
        p[0] = lerp(p[0], c.r, a);
        p[1] = lerp(p[1], c.g, a);
        p[2] = lerp(p[2], c.b, a);
    }

    std::string encodePng(const Image &image)
    {
        if (image.width() < 1 || image.height() < 1)
            throw Error("encodePng: the image is empty");
        std::string out;
        auto append = [](void *context, void *data, int size) {
            static_cast<std::string *>(context)->append(static_cast<const char *>(data), static_cast<std::size_t>(size));
        };
        if (!stbi_write_png_to_func(append, &out, image.width(), image.height(), 3, image.rgb().data(),
                                    image.width() * 3))
            throw Error("encodePng: PNG encoding of a " + std::to_string(image.width()) + " x " +
                        std::to_string(image.height()) + " image failed");
        return out;
    }

    void writePng(const Image &image, const std::string &path)
    {
        writeFileAtomic(path, encodePng(image));
    }

    RGB colourMap(double t)
    {
        // Eleven evenly spaced samples of matplotlib's viridis; linear in between.
        static const RGB stops[] = {{68, 1, 84},    {72, 36, 117},  {65, 68, 135},  {53, 95, 141},
                                    {42, 120, 142}, {33, 145, 140}, {34, 168, 132}, {68, 191, 112},
                                    {122, 209, 81}, {189, 223, 38}, {253, 231, 37}};
        constexpr int n = sizeof(stops) / sizeof(stops[0]);
        if (!(t > 0.0))
            return stops[0];
        if (t >= 1.0)
            return stops[n - 1];
        const double f = t * (n - 1);
        const int i = std::min(static_cast<int>(f), n - 2);
        const double u = f - i;
        return RGB{lerp(stops[i].r, stops[i + 1].r, u), lerp(stops[i].g, stops[i + 1].g, u),
                   lerp(stops[i].b, stops[i + 1].b, u)};
    }

    RGB pathColour(int i)
    {
        // Distinct hues that stay distinguishable on white, dark grey and viridis backgrounds.
        static const RGB palette[] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},  {214, 39, 40},
                                      {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};
        constexpr int n = sizeof(palette) / sizeof(palette[0]);
        const int k = ((i % n) + n) % n;
        return palette[k];
    }

    // ------------------------------------------------------------------------------------------
    // MapRenderer

    MapRenderer::MapRenderer(const OccupancyGrid &grid, double pixelsPerCell)
      : grid_(grid), gridWidth_(grid.width()), gridHeight_(grid.height())
    {
        if (gridWidth_ < 1 || gridHeight_ < 1)
            throw Error("MapRenderer: the grid is empty");
        const int longSide = std::max(gridWidth_, gridHeight_);
        if (!(pixelsPerCell > 0.0))
        {
            if (longSide < 512)
                scale_ = std::ceil(512.0 / longSide);  // integer: every cell a crisp square
            else if (longSide <= 1024)
                scale_ = 1.0;
            else
                scale_ = 1024.0 / longSide;
        }
        else
        {
            if (!std::isfinite(pixelsPerCell))
                throw Error("MapRenderer: pixels per cell must be finite");
            scale_ = pixelsPerCell;
        }
        // The tolerance keeps 3000 cells * (1024 / 3000) at 1024 pixels despite rounding.
        const double w = std::ceil(gridWidth_ * scale_ - 1e-6);
        const double h = std::ceil(gridHeight_ * scale_ - 1e-6);
        if (w > Image::MAX_SIDE || h > Image::MAX_SIDE || w * h > static_cast<double>(Image::MAX_PIXELS))
            throw Error("MapRenderer: " + std::to_string(scale_) + " pixels per cell on a " +
                        std::to_string(gridWidth_) + " x " + std::to_string(gridHeight_) +
                        " grid gives a too large image");
        image_ = Image(std::max(1, static_cast<int>(w)), std::max(1, static_cast<int>(h)), FREE_COLOUR);
    }

    void MapRenderer::drawMap()
    {
        const int iw = image_.width();
        const int ih = image_.height();
        // Cell range [lo, hi) covered by each image column / row; computed once.
        std::vector<int> x0(iw), x1(iw), y0(ih), y1(ih);
        const double eps = 1e-9;
        for (int px = 0; px < iw; ++px)
        {
            x0[px] = std::clamp(static_cast<int>(std::floor(px / scale_ + eps)), 0, gridWidth_ - 1);
            x1[px] = std::clamp(static_cast<int>(std::ceil((px + 1) / scale_ - eps)), x0[px] + 1, gridWidth_);
        }
        for (int py = 0; py < ih; ++py)
        {
            // Image row py spans cell rows from gridHeight - (py + 1) / scale up to gridHeight - py / scale.
            y0[py] = std::clamp(static_cast<int>(std::floor(gridHeight_ - (py + 1) / scale_ + eps)), 0,
                                gridHeight_ - 1);
            y1[py] = std::clamp(static_cast<int>(std::ceil(gridHeight_ - py / scale_ - eps)), y0[py] + 1, gridHeight_);
        }
        const std::vector<std::uint8_t> &cells = grid_.data();
        for (int py = 0; py < ih; ++py)
            for (int px = 0; px < iw; ++px)
            {
                bool occ = false;
                for (int iy = y0[py]; iy < y1[py] && !occ; ++iy)
                {
                    const std::uint8_t *row = cells.data() + static_cast<std::size_t>(iy) * gridWidth_;
                    for (int ix = x0[px]; ix < x1[px]; ++ix)
                        if (row[ix] != OccupancyGrid::FREE)
                        {
                            occ = true;
                            break;
                        }
                }
                image_.setPixel(px, py, occ ? OCCUPIED_COLOUR : FREE_COLOUR);
            }
    }

    void MapRenderer::drawHeatMap(const std::vector<double> &values, double alpha, double minValue, double maxValue)
    {
        const std::size_t n = static_cast<std::size_t>(gridWidth_) * static_cast<std::size_t>(gridHeight_);
        if (values.size() != n)
            throw Error("MapRenderer::drawHeatMap: " + std::to_string(values.size()) + " values for a " +
                        std::to_string(gridWidth_) + " x " + std::to_string(gridHeight_) + " grid");
        double lo = minValue, hi = maxValue;
        if (!std::isfinite(lo) || !std::isfinite(hi))
        {
            double flo = std::numeric_limits<double>::infinity(), fhi = -flo;
            for (double v : values)
                if (std::isfinite(v))
                {
                    flo = std::min(flo, v);
                    fhi = std::max(fhi, v);
                }
            if (!std::isfinite(lo))
                lo = flo;
            if (!std::isfinite(hi))
                hi = fhi;
        }
        if (!std::isfinite(lo) || !std::isfinite(hi))
            return;  // no finite value at all: nothing to draw
        const double span = hi - lo;
        const int iw = image_.width();
        const int ih = image_.height();
        std::vector<int> cx(iw), cy(ih);
        for (int px = 0; px < iw; ++px)
            cx[px] = std::clamp(static_cast<int>(std::floor((px + 0.5) / scale_)), 0, gridWidth_ - 1);
        for (int py = 0; py < ih; ++py)
            cy[py] = std::clamp(static_cast<int>(std::floor(gridHeight_ - (py + 0.5) / scale_)), 0, gridHeight_ - 1);
        for (int py = 0; py < ih; ++py)
            for (int px = 0; px < iw; ++px)
            {
                const double v = values[grid_.index(cx[px], cy[py])];
                if (!std::isfinite(v))
                    continue;
                const double t = span > 0.0 ? (v - lo) / span : 0.5;
                image_.blendPixel(px, py, colourMap(t), alpha);
            }
    }

    void MapRenderer::drawSegment(double ax, double ay, double bx, double by, RGB colour, double halfWidth)
    {
        const int iw = image_.width();
        const int ih = image_.height();
        const int xa = clampToInt(std::floor(std::min(ax, bx) - halfWidth), 0, iw - 1);
        const int xb = clampToInt(std::ceil(std::max(ax, bx) + halfWidth), 0, iw - 1);
        const int ya = clampToInt(std::floor(std::min(ay, by) - halfWidth), 0, ih - 1);
        const int yb = clampToInt(std::ceil(std::max(ay, by) + halfWidth), 0, ih - 1);
        if (std::max(ax, bx) + halfWidth < 0 || std::max(ay, by) + halfWidth < 0 || std::min(ax, bx) - halfWidth > iw ||
            std::min(ay, by) - halfWidth > ih)
            return;  // entirely outside the image
        const double dx = bx - ax, dy = by - ay;
        const double len2 = dx * dx + dy * dy;
        const double r2 = halfWidth * halfWidth;
        for (int y = ya; y <= yb; ++y)
            for (int x = xa; x <= xb; ++x)
            {
                // Distance from the pixel centre to the segment.
                const double qx = x + 0.5 - ax, qy = y + 0.5 - ay;
                double t = len2 > 0.0 ? (qx * dx + qy * dy) / len2 : 0.0;
                t = std::clamp(t, 0.0, 1.0);
                const double ex = qx - t * dx, ey = qy - t * dy;
                if (ex * ex + ey * ey <= r2)
                    image_.setPixel(x, y, colour);
            }
    }

    void MapRenderer::drawPath(const std::vector<std::pair<double, double>> &points, RGB colour, double widthPx)
    {
        // At least half a pixel, so that thin lines never vanish between pixel centres.
        const double limit = 4.0 * Image::MAX_SIDE;
        const double halfWidth = std::clamp(std::isfinite(widthPx) ? widthPx / 2 : 0.5, 0.5, limit);
        auto finite = [](const std::pair<double, double> &p) { return std::isfinite(p.first) && std::isfinite(p.second); };
        if (points.size() == 1 && finite(points[0]))
        {
            double px, py;
            toPixel(points[0].first, points[0].second, px, py);
            drawSegment(px, py, px, py, colour, halfWidth);
            return;
        }
        for (std::size_t i = 1; i < points.size(); ++i)
        {
            if (!finite(points[i - 1]) || !finite(points[i]))
                continue;
            double ax, ay, bx, by;
            toPixel(points[i - 1].first, points[i - 1].second, ax, ay);
            toPixel(points[i].first, points[i].second, bx, by);
            drawSegment(ax, ay, bx, by, colour, halfWidth);
        }
    }

    void MapRenderer::drawPolygon(const std::vector<std::pair<double, double>> &points, RGB colour, double widthPx)
    {
        if (points.empty())
            return;
        std::vector<std::pair<double, double>> closed(points);
        closed.push_back(points.front());
        drawPath(closed, colour, widthPx);
    }

    void MapRenderer::drawMarker(double x, double y, RGB colour, double radiusPx)
    {
        if (!std::isfinite(x) || !std::isfinite(y))
            return;
        const double r = std::clamp(std::isfinite(radiusPx) ? radiusPx : 1.0, 1.0, 4.0 * Image::MAX_SIDE);
        double cx, cy;
        toPixel(x, y, cx, cy);
        const double outer = r + 1.0;
        if (cx + outer < 0 || cy + outer < 0 || cx - outer > image_.width() || cy - outer > image_.height())
            return;
        const int xa = clampToInt(std::floor(cx - outer), 0, image_.width() - 1);
        const int xb = clampToInt(std::ceil(cx + outer), 0, image_.width() - 1);
        const int ya = clampToInt(std::floor(cy - outer), 0, image_.height() - 1);
        const int yb = clampToInt(std::ceil(cy + outer), 0, image_.height() - 1);
        for (int py = ya; py <= yb; ++py)
            for (int px = xa; px <= xb; ++px)
            {
                const double dx = px + 0.5 - cx, dy = py + 0.5 - cy;
                const double d2 = dx * dx + dy * dy;
                if (d2 <= r * r)
                    image_.setPixel(px, py, colour);
                else if (d2 <= outer * outer)
                    image_.setPixel(px, py, RIM_COLOUR);
            }
    }

    void MapRenderer::writePng(const std::string &path) const
    {
        grid::writePng(image_, path);
    }
}  // namespace avin::grid
