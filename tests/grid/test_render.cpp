// Rendering: images, scales, map/heat map/path/marker drawing, PNG output read back with stb_image.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "avin/grid/error.h"
#include "avin/grid/render.h"

// A private copy of stb_image to decode what we wrote, independently of the library's reader.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#include <stb/stb_image.h>

using avin::grid::Image;
using avin::grid::MapRenderer;
using avin::grid::OccupancyGrid;
using avin::grid::RGB;
namespace fs = std::filesystem;
namespace ag = avin::grid;

namespace
{
    const RGB WHITE{255, 255, 255};
    const RGB DARK{64, 64, 64};
    const RGB RED{255, 0, 0};

    class TempDir
    {
    public:
        TempDir()
        {
            static std::atomic<int> counter{0};
            path_ = fs::temp_directory_path() /
                    ("avin_render_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
            fs::remove_all(path_);
            fs::create_directories(path_);
        }
        ~TempDir()
        {
            std::error_code ec;
            fs::remove_all(path_, ec);
        }
        std::string file(const std::string &name) const
        {
            return (path_ / name).string();
        }
        std::size_t count() const
        {
            std::size_t n = 0;
            for ([[maybe_unused]] const auto &e : fs::directory_iterator(path_))
                ++n;
            return n;
        }

    private:
        fs::path path_;
    };

    struct Decoded
    {
        int width{0}, height{0}, channels{0};
        std::vector<unsigned char> pixels;
        RGB at(int x, int y) const
        {
            const std::size_t o = (static_cast<std::size_t>(y) * width + x) * channels;
            return RGB{pixels[o], pixels[o + 1], pixels[o + 2]};
        }
    };

    Decoded readPng(const std::string &path)
    {
        std::ifstream in(path, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        Decoded d;
        unsigned char *p = stbi_load_from_memory(reinterpret_cast<const stbi_uc *>(bytes.data()),
                                                 static_cast<int>(bytes.size()), &d.width, &d.height, &d.channels, 0);
        if (p)
        {
            d.pixels.assign(p, p + static_cast<std::size_t>(d.width) * d.height * d.channels);
            stbi_image_free(p);
        }
        return d;
    }

    std::size_t countColour(const Image &img, RGB c)
    {
        std::size_t n = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                n += img.pixel(x, y) == c;
        return n;
    }
}  // namespace

TEST(RenderImage, PixelsAndBounds)
{
    Image img(3, 2, RGB{1, 2, 3});
    EXPECT_EQ(img.width(), 3);
    EXPECT_EQ(img.height(), 2);
    EXPECT_EQ(img.rgb().size(), 18u);
    EXPECT_EQ(img.pixel(2, 1), (RGB{1, 2, 3}));
    img.setPixel(2, 1, RED);
    EXPECT_EQ(img.pixel(2, 1), RED);
    EXPECT_EQ(img.rgb()[15], 255);
    img.setPixel(-1, 0, RED);  // ignored
    img.setPixel(3, 0, RED);
    EXPECT_EQ(img.pixel(5, 5), RGB{});
    img.blendPixel(0, 0, RGB{201, 202, 203}, 0.5);
    EXPECT_EQ(img.pixel(0, 0), (RGB{101, 102, 103}));
    EXPECT_THROW(Image(0, 5), avin::Error);
    EXPECT_THROW(Image(Image::MAX_SIDE + 1, 1), avin::Error);
    EXPECT_THROW(Image(Image::MAX_SIDE, Image::MAX_SIDE), avin::Error);
}

TEST(RenderPng, WritesMapAndMarkerReadBackWithStb)
{
    TempDir dir;
    // 4 x 3 cells; (0, 2) is the top-left cell, (3, 0) the bottom-right one.
    OccupancyGrid g(4, 3);
    g.set(0, 2, true);
    g.set(3, 0, true);
    MapRenderer r(g, 10.0);
    EXPECT_DOUBLE_EQ(r.pixelsPerCell(), 10.0);
    r.drawMap();
    r.drawMarker(1.5, 1.5, RED, 3.0);
    const std::string path = dir.file("map.png");
    r.writePng(path);
    EXPECT_EQ(dir.count(), 1u);  // no temporary file left

    const Decoded d = readPng(path);
    ASSERT_EQ(d.width, 40);
    ASSERT_EQ(d.height, 30);
    ASSERT_EQ(d.channels, 3);
    EXPECT_EQ(d.at(5, 5), DARK);     // top-left of the image = top-left cell
    EXPECT_EQ(d.at(35, 25), DARK);   // bottom-right cell
    EXPECT_EQ(d.at(35, 5), WHITE);
    EXPECT_EQ(d.at(5, 25), WHITE);
    EXPECT_EQ(d.at(15, 15), RED);    // cell (1, 1) centre
    EXPECT_EQ(d.at(15, 11), (RGB{0, 0, 0}));  // the marker's rim, 4 px above its centre
    EXPECT_EQ(d.at(15, 9), WHITE);

    EXPECT_THROW(ag::writePng(r.image(), dir.file("missing/x.png")), avin::Error);
    EXPECT_EQ(dir.count(), 1u);
}

TEST(RenderScale, AutomaticScaleAndDownsampling)
{
    EXPECT_DOUBLE_EQ(MapRenderer(OccupancyGrid(32, 32)).pixelsPerCell(), 16.0);
    EXPECT_EQ(MapRenderer(OccupancyGrid(32, 32)).image().width(), 512);
    const MapRenderer sandbox(OccupancyGrid(384, 384));
    EXPECT_DOUBLE_EQ(sandbox.pixelsPerCell(), 2.0);
    EXPECT_EQ(sandbox.image().height(), 768);
    EXPECT_DOUBLE_EQ(MapRenderer(OccupancyGrid(604, 307)).pixelsPerCell(), 1.0);

    // 3000 cells wide: downsampled to 1024 px; a single occupied cell stays visible.
    OccupancyGrid wide(3000, 10);
    wide.set(1500, 5, true);
    MapRenderer r(wide);
    EXPECT_LT(r.pixelsPerCell(), 1.0);
    EXPECT_EQ(r.image().width(), 1024);
    EXPECT_EQ(r.image().height(), 4);
    r.drawMap();
    const std::size_t dark = countColour(r.image(), DARK);
    EXPECT_GE(dark, 1u);
    EXPECT_LE(dark, 4u);
    bool nearColumn = false;
    for (int y = 0; y < r.image().height(); ++y)
        nearColumn = nearColumn || r.image().pixel(512, y) == DARK || r.image().pixel(511, y) == DARK;
    EXPECT_TRUE(nearColumn);

    EXPECT_THROW(MapRenderer(OccupancyGrid(100, 100), 1e6), avin::Error);
    EXPECT_THROW(MapRenderer(OccupancyGrid(100, 100), INFINITY), avin::Error);
    EXPECT_THROW(MapRenderer{OccupancyGrid{}}, avin::Error);
}

TEST(RenderHeatMap, ColoursValuesAndSkipsNonFinite)
{
    OccupancyGrid g(3, 1);
    MapRenderer r(g, 4.0);
    r.drawMap();
    r.drawHeatMap({0.0, 10.0, std::nan("")}, 1.0);
    EXPECT_EQ(r.image().pixel(1, 1), ag::colourMap(0.0));
    EXPECT_EQ(r.image().pixel(5, 1), ag::colourMap(1.0));
    EXPECT_EQ(r.image().pixel(9, 1), WHITE);
    // A fixed range; half opacity over white.
    MapRenderer h(g, 4.0);
    h.drawHeatMap({5.0, INFINITY, -1.0}, 0.5, 0.0, 10.0);
    const RGB mid = ag::colourMap(0.5);
    EXPECT_EQ(h.image().pixel(0, 0).g, static_cast<std::uint8_t>(std::lround((255 + mid.g) / 2.0)));
    EXPECT_EQ(h.image().pixel(4, 0), WHITE);
    EXPECT_THROW(h.drawHeatMap({1.0}, 1.0), avin::Error);
    h.drawHeatMap({NAN, NAN, NAN}, 1.0);  // nothing to draw, no failure

    // The colour map runs dark to light (monotone luminance) and clamps.
    double last = -1.0;
    for (int i = 0; i <= 50; ++i)
    {
        const RGB c = ag::colourMap(i / 50.0);
        const double lum = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
        EXPECT_GT(lum, last);
        last = lum;
    }
    EXPECT_EQ(ag::colourMap(-3.0), ag::colourMap(0.0));
    EXPECT_EQ(ag::colourMap(7.0), ag::colourMap(1.0));
    EXPECT_EQ(ag::colourMap(NAN), ag::colourMap(0.0));
}

TEST(RenderShapes, PathPolygonAndHostileCoordinates)
{
    OccupancyGrid g(10, 10);
    MapRenderer r(g, 10.0);
    r.drawMap();
    const RGB blue = ag::pathColour(0);
    // Horizontal path along cell row 5's centre line: image row (10 - 5.5) * 10 = 45.
    r.drawPath({{0.5, 5.5}, {9.5, 5.5}}, blue, 3.0);
    EXPECT_EQ(r.image().pixel(50, 45), blue);
    EXPECT_EQ(r.image().pixel(50, 44), blue);
    EXPECT_EQ(r.image().pixel(50, 40), WHITE);
    EXPECT_EQ(r.image().pixel(2, 45), WHITE);  // before the first point

    const RGB orange = ag::pathColour(1);
    r.drawPolygon({{2, 2}, {8, 2}, {8, 8}, {2, 8}}, orange, 1.0);
    EXPECT_EQ(r.image().pixel(20, 50), orange);  // left edge x = 20
    EXPECT_EQ(r.image().pixel(50, 79), orange);  // bottom edge y = (10 - 2) * 10 = 80
    EXPECT_EQ(r.image().pixel(50, 60), WHITE);   // inside

    const Image before = r.image();
    r.drawPath({{NAN, 1.0}, {1.0, 1.0}}, RED, 2.0);
    r.drawPath({{1e300, -1e300}, {-1e300, 1e300}}, RED, 1e300);  // clipped to the image, finishes
    r.drawPath({}, RED, 2.0);
    r.drawPolygon({}, RED, 2.0);
    r.drawMarker(NAN, 1.0, RED, 3.0);
    r.drawMarker(-1e9, 1e9, RED, 3.0);
    EXPECT_EQ(before.rgb().size(), r.image().rgb().size());

    // Single point: a dot.
    MapRenderer d(g, 10.0);
    d.drawPath({{3.5, 3.5}}, RED, 4.0);
    EXPECT_EQ(d.image().pixel(35, 65), RED);
}

TEST(RenderPalette, DistinctAndCycling)
{
    for (int i = 0; i < 8; ++i)
        for (int j = i + 1; j < 8; ++j)
            EXPECT_NE(ag::pathColour(i), ag::pathColour(j));
    EXPECT_EQ(ag::pathColour(8), ag::pathColour(0));
    EXPECT_EQ(ag::pathColour(-1), ag::pathColour(7));
    EXPECT_NE(ag::pathColour(0), WHITE);
}
