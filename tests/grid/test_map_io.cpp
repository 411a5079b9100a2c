// Map file formats: bundled maps, hand-written files, round trips, and hostile input for every reader.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "avin/grid/render.h"

// A private copy of stb_image_write to produce grey and RGBA PNG inputs.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#include <stb/stb_image_write.h>

using avin::InputError;
using avin::grid::OccupancyGrid;
namespace fs = std::filesystem;
namespace ag = avin::grid;

namespace
{
    const std::string MAPS = AVIN_SOURCE_DIR "/maps/";

    /** A fresh directory, removed with everything in it at the end of the test. */
    class TempDir
    {
    public:
        TempDir()
        {
            static std::atomic<int> counter{0};
            path_ = fs::temp_directory_path() /
                    ("avin_map_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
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
        std::vector<std::string> entries() const
        {
            std::vector<std::string> out;
            for (const auto &e : fs::directory_iterator(path_))
                out.push_back(e.path().filename().string());
            std::sort(out.begin(), out.end());
            return out;
        }

    private:
        fs::path path_;
    };

    void writeBytes(const std::string &path, const std::string &bytes)
    {
        std::ofstream out(path, std::ios::binary);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }

    std::string readBytes(const std::string &path)
    {
        std::ifstream in(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }

    std::string lower(std::string s)
    {
        for (char &c : s)
            c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return s;
    }

    /** @p f must throw avin::InputError whose message names @p file and contains @p hint. */
    template <typename F>
    void expectInputError(F f, const std::string &file, const std::string &hint)
    {
        SCOPED_TRACE("expecting an InputError about '" + hint + "' in " + file);
        try
        {
            f();
            ADD_FAILURE() << "no exception";
        }
        catch (const InputError &e)
        {
            const std::string m = e.what();
            EXPECT_NE(m.find(fs::path(file).filename().string()), std::string::npos) << m;
            EXPECT_NE(lower(m).find(lower(hint)), std::string::npos) << m;
        }
        catch (const std::exception &e)
        {
            ADD_FAILURE() << "wrong exception type: " << e.what();
        }
    }

    /** A binary PGM, rows top first. */
    std::string pgm(int w, int h, const std::vector<int> &values, int maxval = 255)
    {
        std::string s = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n" + std::to_string(maxval) + "\n";
        for (int v : values)
        {
            if (maxval > 255)
                s += static_cast<char>(v >> 8);
            s += static_cast<char>(v & 255);
        }
        return s;
    }

    std::string yamlFor(const std::string &image, const std::string &extra = "", const std::string &res = "0.5",
                        const std::string &origin = "[1.5, -2.0, 0.0]")
    {
        return "image: " + image + "\nresolution: " + res + "\norigin: " + origin +
               "\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n" + extra;
    }

    /** Occupancy of the single image row, left to right (iy = 0 for a 1-row image). */
    std::string rowOf(const OccupancyGrid &g, int iy = 0)
    {
        std::string s;
        for (int ix = 0; ix < g.width(); ++ix)
            s += g.occupied(ix, iy) ? '#' : '.';
        return s;
    }

    void pngAppend(void *context, void *data, int size)
    {
        static_cast<std::string *>(context)->append(static_cast<const char *>(data), static_cast<std::size_t>(size));
    }

    std::string pngBytes(int w, int h, int comp, const std::vector<unsigned char> &pixels)
    {
        std::string out;
        stbi_write_png_to_func(pngAppend, &out, w, h, comp, pixels.data(), w * comp);
        return out;
    }

    std::uint32_t crc32(const std::string &bytes)
    {
        std::uint32_t c = 0xffffffffu;
        for (unsigned char b : bytes)
        {
            c ^= b;
            for (int k = 0; k < 8; ++k)
                c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
        }
        return c ^ 0xffffffffu;
    }

    std::string bigEndian32(std::uint32_t v)
    {
        return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
    }

    /** `png` with its first IDAT chunk's data replaced by `idat` (a valid chunk: length and CRC fixed). */
    std::string pngWithIdat(const std::string &png, const std::string &idat)
    {
        const std::size_t at = png.find("IDAT");
        const std::size_t oldLength = (static_cast<unsigned char>(png[at - 4]) << 24) |
                                      (static_cast<unsigned char>(png[at - 3]) << 16) |
                                      (static_cast<unsigned char>(png[at - 2]) << 8) | static_cast<unsigned char>(png[at - 1]);
        const std::string chunk = "IDAT" + idat;
        return png.substr(0, at - 4) + bigEndian32(static_cast<std::uint32_t>(idat.size())) + chunk +
               bigEndian32(crc32(chunk)) + png.substr(at + 4 + oldLength + 4);
    }
}  // namespace

// ------------------------------------------------------------------------------------------------
// Bundled maps (pixel values checked against the raw PGMs: 0 black, 205 unknown grey, 254/255 free)

TEST(MapIoMapServer, LoadsBundledDepot)
{
    const OccupancyGrid g = ag::loadMapServer(MAPS + "depot.yaml");
    EXPECT_EQ(g.width(), 604);
    EXPECT_EQ(g.height(), 307);
    EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
    EXPECT_DOUBLE_EQ(g.originX(), 0.0);
    EXPECT_DOUBLE_EQ(g.originY(), 0.0);
    // Image (157, row 0) is black: the top row of the map is iy = 306.
    EXPECT_TRUE(g.occupied(157, 306));
    EXPECT_FALSE(g.occupied(157, 0));
    EXPECT_TRUE(g.isFree(226, 306));
    // Grey 205 is p = 0.196 < depot's free_thresh 0.25: free here.
    EXPECT_TRUE(g.isFree(0, 306));
    EXPECT_EQ(g.countOccupied(), 5947u);  // exactly the black pixels
    EXPECT_EQ(ag::loadAnyMap(MAPS + "depot.yaml"), g);
}

TEST(MapIoMapServer, LoadsBundledTb3SandboxWithHeaderComment)
{
    const OccupancyGrid g = ag::loadMapServer(MAPS + "tb3_sandbox.yaml");  // no mode key: trinary
    EXPECT_EQ(g.width(), 384);
    EXPECT_EQ(g.height(), 384);
    EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
    EXPECT_DOUBLE_EQ(g.originX(), -10.0);
    EXPECT_DOUBLE_EQ(g.originY(), -10.0);
    // Grey 205 is p = 0.19608 >= free_thresh 0.196: unknown, loaded as occupied.
    EXPECT_TRUE(g.occupied(0, 383));
    EXPECT_TRUE(g.occupied(178, 383 - 132));  // black pixel (178, 132)
    EXPECT_TRUE(g.isFree(180, 383 - 133));    // free pixel (180, 133)
    EXPECT_EQ(g.countOccupied(), 870u + 138683u);  // black + unknown
}

TEST(MapIoMapServer, LoadsBundledWarehouse)
{
    const OccupancyGrid g = ag::loadMapServer(MAPS + "warehouse.yaml");
    EXPECT_EQ(g.width(), 1006);
    EXPECT_EQ(g.height(), 1674);
    EXPECT_DOUBLE_EQ(g.resolution(), 0.03);
    EXPECT_DOUBLE_EQ(g.originX(), -15.1);
    EXPECT_DOUBLE_EQ(g.originY(), -25.0);
    EXPECT_TRUE(g.occupied(9, 1673));  // black pixel (9, row 0)
    EXPECT_TRUE(g.isFree(10, 1673));   // 254 at (10, row 0)
    EXPECT_TRUE(g.occupied(0, 1673));  // 205 is unknown with free_thresh 0.1
    EXPECT_EQ(g.countOccupied(), 30951u + 230801u);
}

// ------------------------------------------------------------------------------------------------
// Hand-written images: orientation, thresholds, formats

TEST(MapIoImage, TopLeftBlackPixelIsTopRowCell)
{
    TempDir dir;
    const std::string path = dir.file("corner.pgm");
    writeBytes(path, pgm(3, 2, {0, 254, 254, 254, 254, 254}));
    const OccupancyGrid g = ag::loadImageMap(path, 0.25, 1.0, 2.0);
    ASSERT_EQ(g.width(), 3);
    ASSERT_EQ(g.height(), 2);
    EXPECT_TRUE(g.occupied(0, 1));
    EXPECT_EQ(g.countOccupied(), 1u);
    EXPECT_DOUBLE_EQ(g.resolution(), 0.25);
    EXPECT_DOUBLE_EQ(g.originX(), 1.0);
    EXPECT_DOUBLE_EQ(g.originY(), 2.0);
    // Through the YAML loader and loadAnyMap (resolution 1, origin 0) too.
    writeBytes(dir.file("corner.yaml"), yamlFor("corner.pgm"));
    const OccupancyGrid y = ag::loadMapServer(dir.file("corner.yaml"));
    EXPECT_TRUE(y.occupied(0, 1));
    EXPECT_EQ(y.countOccupied(), 1u);
    EXPECT_DOUBLE_EQ(y.originX(), 1.5);
    EXPECT_DOUBLE_EQ(y.originY(), -2.0);
    const OccupancyGrid a = ag::loadAnyMap(path);
    EXPECT_DOUBLE_EQ(a.resolution(), 1.0);
    EXPECT_TRUE(a.occupied(0, 1));
}

TEST(MapIoImage, TrinaryThresholdsAndNegate)
{
    TempDir dir;
    const std::string path = dir.file("t.pgm");
    // p = (255 - v) / 255: 1, 0.608 (unknown), 0.216 (unknown), 0.0039 (free), 0 (free)
    writeBytes(path, pgm(5, 1, {0, 100, 200, 254, 255}));
    EXPECT_EQ(rowOf(ag::loadImageMap(path, 1, 0, 0)), "###..");
    EXPECT_EQ(rowOf(ag::loadImageMap(path, 1, 0, 0, 0.65, 0.5)), "##...");
    // negate: p = v / 255
    EXPECT_EQ(rowOf(ag::loadImageMap(path, 1, 0, 0, 0.65, 0.196, true)), ".####");
}

TEST(MapIoImage, AsciiAndSixteenBitPgm)
{
    TempDir dir;
    const std::string ascii = dir.file("a.pgm");
    writeBytes(ascii, "P2\n# comment line\n3 2 # trailing comment\n# another\n1000\n0 1000 1000\n1000 1000 500\n");
    const OccupancyGrid g = ag::loadImageMap(ascii, 1, 0, 0);
    EXPECT_EQ(g.toAscii(), "#..\n..#\n");

    const std::string wide = dir.file("w.pgm");
    writeBytes(wide, pgm(3, 1, {0, 65535, 60000}, 65535));
    EXPECT_EQ(rowOf(ag::loadImageMap(wide, 1, 0, 0)), "#..");
}

TEST(MapIoImage, PngGreyRgbAndAlpha)
{
    TempDir dir;
    // Grey: black top-left, white elsewhere.
    const std::string grey = dir.file("g.png");
    writeBytes(grey, pngBytes(2, 2, 1, {0, 255, 255, 255}));
    EXPECT_EQ(ag::loadImageMap(grey, 1, 0, 0).toAscii(), "#.\n..\n");

    // RGB: mean of the channels. (100, 150, 200) has mean 150: p = 0.41, unknown -> occupied;
    // (250, 255, 254) is free; pure red has mean 85: p = 0.67 -> occupied.
    const std::string rgb = dir.file("c.png");
    writeBytes(rgb, pngBytes(3, 1, 3, {100, 150, 200, 250, 255, 254, 255, 0, 0}));
    EXPECT_EQ(rowOf(ag::loadImageMap(rgb, 1, 0, 0)), "#.#");

    // RGBA: alpha is ignored (a transparent white pixel stays free).
    const std::string rgba = dir.file("a.png");
    writeBytes(rgba, pngBytes(2, 1, 4, {255, 255, 255, 0, 0, 0, 0, 255}));
    EXPECT_EQ(rowOf(ag::loadImageMap(rgba, 1, 0, 0)), ".#");

    // Grey + alpha, through a YAML file.
    const std::string ga = dir.file("ga.png");
    writeBytes(ga, pngBytes(2, 1, 2, {0, 0, 255, 17}));
    writeBytes(dir.file("ga.yaml"), yamlFor("ga.png"));
    EXPECT_EQ(rowOf(ag::loadMapServer(dir.file("ga.yaml"))), "#.");

    // A PNG written by our renderer loads back as the same map.
    OccupancyGrid map = OccupancyGrid::fromAscii("#..#\n.#..\n");
    ag::MapRenderer r(map, 1.0);
    r.drawMap();
    r.writePng(dir.file("render.png"));
    EXPECT_EQ(ag::loadAnyMap(dir.file("render.png")), map);
}

TEST(MapIoMapServer, ModesRawAndScale)
{
    TempDir dir;
    writeBytes(dir.file("raw.pgm"), pgm(6, 1, {0, 10, 50, 99, 100, 255}));
    writeBytes(dir.file("raw.yaml"), yamlFor("raw.pgm", "mode: raw\n"));
    // raw: value = occupancy percent; p = v / 100 with the thresholds; > 100 unknown -> occupied.
    EXPECT_EQ(rowOf(ag::loadMapServer(dir.file("raw.yaml"))), "..####");
    std::string negated = yamlFor("raw.pgm", "mode: raw\n");
    negated.replace(negated.find("negate: 0"), 9, "negate: 1");
    writeBytes(dir.file("raw_negate.yaml"), negated);
    EXPECT_EQ(rowOf(ag::loadMapServer(dir.file("raw_negate.yaml"))), "..####");  // negate has no effect in raw

    writeBytes(dir.file("s.pgm"), pgm(5, 1, {0, 100, 200, 254, 255}));
    writeBytes(dir.file("scale.yaml"), yamlFor("s.pgm", "mode: scale\n"));
    writeBytes(dir.file("tri.yaml"), yamlFor("s.pgm", "mode: trinary\n"));
    EXPECT_EQ(rowOf(ag::loadMapServer(dir.file("scale.yaml"))), "###..");
    EXPECT_EQ(rowOf(ag::loadMapServer(dir.file("tri.yaml"))), "###..");
    // negate accepts true/false
    writeBytes(dir.file("neg.yaml"), "image: s.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: true\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    EXPECT_EQ(rowOf(ag::loadMapServer(dir.file("neg.yaml"))), ".####");
}

TEST(MapIoMapServer, SaveLoadRoundTripIsExact)
{
    TempDir dir;
    std::mt19937 rng(7);
    OccupancyGrid g(37, 23, 0.1, -1.2345678912345678, 1.0 / 3.0);
    for (int iy = 0; iy < g.height(); ++iy)
        for (int ix = 0; ix < g.width(); ++ix)
            g.set(ix, iy, rng() % 3 == 0);
    g.set(0, g.height() - 1, true);
    const std::string yaml = dir.file("saved.yaml");
    ag::saveMapServer(g, yaml);
    EXPECT_EQ(dir.entries(), (std::vector<std::string>{"saved.pgm", "saved.yaml"}));
    EXPECT_NE(readBytes(yaml).find("image: saved.pgm"), std::string::npos);
    const OccupancyGrid back = ag::loadMapServer(yaml);
    EXPECT_EQ(back, g);
    EXPECT_EQ(ag::loadAnyMap(yaml), g);
    // The PGM's first pixel is the top-left cell.
    const std::string img = readBytes(dir.file("saved.pgm"));
    EXPECT_EQ(static_cast<unsigned char>(img[img.size() - 37 * 23]), 0u);

    // Saving again over the same files works (atomic replace).
    g.set(1, 1, !g.occupied(1, 1));
    ag::saveMapServer(g, yaml);
    EXPECT_EQ(ag::loadMapServer(yaml), g);
    EXPECT_EQ(dir.entries().size(), 2u);
}

// ------------------------------------------------------------------------------------------------
// MovingAI

TEST(MapIoMovingAI, LoadsHandWrittenMap)
{
    TempDir dir;
    const std::string path = dir.file("tiny.map");
    writeBytes(path, "type octile\nheight 3\nwidth 4\nmap\n.@..\n..T.\nGS.W\n");
    const OccupancyGrid g = ag::loadMovingAIMap(path);
    ASSERT_EQ(g.width(), 4);
    ASSERT_EQ(g.height(), 3);
    EXPECT_DOUBLE_EQ(g.resolution(), 1.0);
    EXPECT_DOUBLE_EQ(g.originX(), 0.0);
    EXPECT_EQ(g.toAscii(), ".#..\n..#.\n...#\n");
    // MovingAI (1, 0) is '@': our cell (1, H - 1 - 0).
    int ix = 0, iy = 0;
    ag::movingAIToCell(1, 0, 3, ix, iy);
    EXPECT_EQ(ix, 1);
    EXPECT_EQ(iy, 2);
    EXPECT_TRUE(g.occupied(ix, iy));
    int x = 0, y = 0;
    ag::cellToMovingAI(ix, iy, 3, x, y);
    EXPECT_EQ(x, 1);
    EXPECT_EQ(y, 0);
    EXPECT_EQ(ag::loadAnyMap(path), g);

    // CRLF line ends and width-before-height also load.
    writeBytes(dir.file("crlf.map"), "type octile\r\nwidth 4\r\nheight 3\r\nmap\r\n.@..\r\n..T.\r\nGS.W\r\n");
    EXPECT_EQ(ag::loadMovingAIMap(dir.file("crlf.map")), g);
}

TEST(MapIoMovingAI, MapRoundTrip)
{
    TempDir dir;
    std::mt19937 rng(3);
    OccupancyGrid g(17, 9);
    for (int iy = 0; iy < g.height(); ++iy)
        for (int ix = 0; ix < g.width(); ++ix)
            g.set(ix, iy, rng() % 4 == 0);
    const std::string path = dir.file("r.map");
    ag::saveMovingAIMap(g, path);
    EXPECT_EQ(ag::loadMovingAIMap(path), g);
    const std::string text = readBytes(path);
    EXPECT_EQ(text.rfind("type octile\nheight 9\nwidth 17\nmap\n", 0), 0u);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"r.map"});
}

TEST(MapIoMovingAI, ScenLoadConvertAndRoundTrip)
{
    TempDir dir;
    const std::string path = dir.file("arena.map.scen");
    writeBytes(path, "version 1\n"
                     "0\tarena.map\t49\t49\t1\t11\t1\t12\t1.00000000\n"
                     "\n"
                     "3 arena.map 49 49   10 20\t30 40 28.72792206\r\n");
    const std::vector<ag::ScenarioEntry> s = ag::loadMovingAIScen(path);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].bucket, 0);
    EXPECT_EQ(s[0].map, "arena.map");
    EXPECT_EQ(s[0].mapWidth, 49);
    EXPECT_EQ(s[0].mapHeight, 49);
    EXPECT_EQ(s[0].startX, 1);
    EXPECT_EQ(s[0].startY, 11);
    EXPECT_EQ(s[0].goalY, 12);
    EXPECT_DOUBLE_EQ(s[0].optimalLength, 1.0);
    EXPECT_EQ(s[1].bucket, 3);
    EXPECT_EQ(s[1].goalX, 30);
    EXPECT_DOUBLE_EQ(s[1].optimalLength, 28.72792206);
    int ix = 0, iy = 0;
    s[0].startCell(ix, iy);
    EXPECT_EQ(ix, 1);
    EXPECT_EQ(iy, 49 - 1 - 11);
    s[1].goalCell(ix, iy);
    EXPECT_EQ(ix, 30);
    EXPECT_EQ(iy, 8);
    ag::ScenarioEntry e = s[1];
    e.setStartCell(4, 48);
    EXPECT_EQ(e.startX, 4);
    EXPECT_EQ(e.startY, 0);

    std::vector<ag::ScenarioEntry> out = s;
    out.push_back(e);
    out.back().optimalLength = 0.1 + 0.2;  // not exactly representable in few digits
    const std::string saved = dir.file("saved.scen");
    ag::saveMovingAIScen(out, saved);
    EXPECT_EQ(ag::loadMovingAIScen(saved), out);
    EXPECT_EQ(readBytes(saved).rfind("version 1\n", 0), 0u);

    writeBytes(dir.file("v10.scen"), "version 1.0\n");
    EXPECT_TRUE(ag::loadMovingAIScen(dir.file("v10.scen")).empty());
}

// ------------------------------------------------------------------------------------------------
// Hostile input, every reader

TEST(MapIoHostile, CorruptPgm)
{
    TempDir dir;
    const std::string p = dir.file("bad.pgm");
    auto load = [&] { ag::loadImageMap(p, 1, 0, 0); };
    auto check = [&](const std::string &bytes, const std::string &hint) {
        writeBytes(p, bytes);
        expectInputError(load, p, hint);
    };
    check(pgm(4, 4, {0, 0, 0}), "truncated");
    check("P5\n100000000 100000000\n255\n\xff", "oversized");
    check("P5\n70000 1\n255\n", "oversized");
    check("P5\n40000 40000\n255\n", "oversized");  // each side fits, the product does not
    check("P5\n99999999999999999999999 2\n255\n", "oversized");
    check("P5\n0 5\n255\n", "at least 1");
    check("P5\n-4 5\n255\n", "width");
    check("P5\nabc 5\n255\n", "width");
    check("P5\n4 5\n0\n", "maxval");
    check("P5\n4 5\n70000\n", "maxval");
    check("P5\n4 5", "truncated");
    check("P5\n4 5\n255", "truncated");
    check("P5", "whitespace");
    check("P5\n2 1\n100\n\x05\xc8", "above maxval");
    check("P6\n2 2\n255\n............", "P6");
    check("XY\n2 2\n255\n", "magic");
    check("", "empty");
    check("P2\n3 1\n255\n0 1", "truncated");
    check("P2\n3 1\n255\n0 x 1", "pixel value");
    check("P2\n3 1\n255\n0 256 1", "above maxval");
    std::mt19937 rng(11);
    std::string garbage(4096, '\0');
    for (char &c : garbage)
        c = static_cast<char>(rng());
    garbage[0] = '\x01';
    check(garbage, "magic");
    // Missing file, a directory.
    expectInputError([&] { ag::loadImageMap(dir.file("nope.pgm"), 1, 0, 0); }, "nope.pgm", "not found");
    expectInputError([&] { ag::loadImageMap(dir.file(""), 1, 0, 0); }, dir.file(""), "regular file");
}

TEST(MapIoHostile, BadImageParameters)
{
    TempDir dir;
    const std::string p = dir.file("ok.pgm");
    writeBytes(p, pgm(1, 1, {0}));
    expectInputError([&] { ag::loadImageMap(p, -1, 0, 0); }, p, "resolution");
    expectInputError([&] { ag::loadImageMap(p, std::nan(""), 0, 0); }, p, "resolution");
    expectInputError([&] { ag::loadImageMap(p, 1, INFINITY, 0); }, p, "origin");
    expectInputError([&] { ag::loadImageMap(p, 1, 0, 0, 1.5, 0.1); }, p, "occupied_thresh");
    expectInputError([&] { ag::loadImageMap(p, 1, 0, 0, 0.5, 0.6); }, p, "less than");
}

TEST(MapIoHostile, CorruptPng)
{
    TempDir dir;
    const std::string good = pngBytes(8, 8, 1, std::vector<unsigned char>(64, 128));
    const std::string p = dir.file("bad.png");
    auto load = [&] { ag::loadImageMap(p, 1, 0, 0); };
    writeBytes(p, good.substr(0, good.size() / 2));
    expectInputError(load, p, "PNG");
    writeBytes(p, good.substr(0, 8) + std::string(100, 'z'));
    expectInputError(load, p, "PNG");
    // A header claiming 100000 x 100000 pixels.
    std::string ihdr("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\0\0\0\0\0\0\0\0", 33);
    writeBytes(p, ihdr + std::string(64, '\0'));
    expectInputError(load, p, "PNG");
    // A well-formed PNG whose IDAT holds a zlib block of the reserved type 3: stb fails without a
    // reason (stbi_failure_reason() is NULL), which once crashed the message's string concatenation.
    writeBytes(p, pngWithIdat(good, std::string("\x78\x01\x07\x00\x00\x00\x00", 7)));
    expectInputError(load, p, "PNG data");
}

TEST(MapIoHostile, CorruptYaml)
{
    TempDir dir;
    writeBytes(dir.file("m.pgm"), pgm(2, 2, {0, 254, 254, 254}));
    const std::string y = dir.file("bad.yaml");
    auto check = [&](const std::string &text, const std::string &hint) {
        writeBytes(y, text);
        expectInputError([&] { ag::loadMapServer(y); }, y, hint);
    };
    check(yamlFor("m.pgm", "", "-0.05"), "resolution");
    check(yamlFor("m.pgm", "", "0"), "resolution");
    check(yamlFor("m.pgm", "", ".nan"), "finite");
    check(yamlFor("m.pgm", "", "nan"), "finite");
    check(yamlFor("m.pgm", "", "abc"), "resolution: expected a number");
    check(yamlFor("m.pgm", "", "0.05abc"), "expected a number");
    check(yamlFor("m.pgm", "", "[1, 2]"), "resolution");
    check(yamlFor("m.pgm", "", "0.05", "[.inf, 0, 0]"), "origin x");
    check(yamlFor("m.pgm", "", "0.05", "[0, 0]"), "origin");
    check(yamlFor("m.pgm", "", "0.05", "[0, 0, 0.5]"), "yaw");
    check(yamlFor("m.pgm", "mode: fancy\n"), "unknown mode");
    check(yamlFor("m.pgm", "colour: blue\n"), "unknown key");
    check(yamlFor("m.pgm", "resolution: 2\n"), "duplicate");
    check("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 1.5\nfree_thresh: 0.1\n", "occupied_thresh");
    check("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.6\nfree_thresh: -0.1\n", "free_thresh");
    check("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.5\nfree_thresh: 0.5\n", "less than");
    check("image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: maybe\noccupied_thresh: 0.6\nfree_thresh: 0.1\n",
          "negate");
    for (const char *key : {"image", "resolution", "origin", "occupied_thresh", "free_thresh"})
    {
        std::string text = yamlFor("m.pgm");
        const std::size_t at = text.find(std::string(key) + ":");
        text.erase(at, text.find('\n', at) - at + 1);
        check(text, std::string("missing required key '") + key + "'");
    }
    check(yamlFor("missing.pgm"), "not found");
    check(yamlFor("m.pgm") + "bad: [unclosed\n", "invalid YAML");
    check("- a\n- b\n", "mapping");
    check("", "empty");
    check(std::string(5000, '[') + std::string(5000, ']'), "nesting too deep");
    std::mt19937 rng(5);
    std::string garbage(2048, '\0');
    for (char &c : garbage)
        c = static_cast<char>(rng());
    writeBytes(y, garbage);
    try
    {
        ag::loadMapServer(y);
        ADD_FAILURE() << "garbage YAML accepted";
    }
    catch (const InputError &e)
    {
        const std::string m = e.what();
        EXPECT_NE(m.find("bad.yaml"), std::string::npos) << m;
        // No raw input bytes in the message.
        EXPECT_TRUE(std::all_of(m.begin(), m.end(), [](char c) { return c >= 0x20 && c < 0x7f; })) << m;
    }
    expectInputError([&] { ag::loadMapServer(dir.file("absent.yaml")); }, "absent.yaml", "not found");
    // The image's own errors name the image.
    writeBytes(dir.file("trunc.pgm"), "P5\n4 4\n255\n\x01");
    check(yamlFor("trunc.pgm"), "truncated");
}

TEST(MapIoHostile, CorruptMovingAIMap)
{
    TempDir dir;
    const std::string p = dir.file("bad.map");
    auto check = [&](const std::string &text, const std::string &hint) {
        writeBytes(p, text);
        expectInputError([&] { ag::loadMovingAIMap(p); }, p, hint);
    };
    check("", "empty");
    check("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", "line 6, column 2");
    check("type octile\nheight 2\nwidth 3\nmap\n...\n.. \n", "bad map character");
    check("type octile\nheight 2\nwidth 3\nmap\n...\n....\n", "4 characters");
    check("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "truncated");
    check("type octile\nheight 2\nwidth 3\nmap\n...\n...\n...\n", "after the 2 map rows");
    check("type octile\nwidth 3\nmap\n...\n", "missing 'height'");
    check("type octile\nheight 2\nmap\n...\n", "missing 'width'");
    check("height 2\nwidth 3\nmap\n...\n...\n", "type octile");
    check("type octile\nheight 2\nwidth 3\n", "missing 'map'");
    check("type octile\nheight -2\nwidth 3\nmap\n", "at least 1");
    check("type octile\nheight two\nwidth 3\nmap\n", "integer");
    check("type octile\nheight 100000000\nwidth 100000000\nmap\n", "oversized");
    check("type octile\nheight 99999999999999\nwidth 3\nmap\n", "integer");
    check("type hex\nheight 2\nwidth 3\nmap\n", "type");
    check("type octile\nheight 2\nheight 2\nwidth 3\nmap\n", "duplicate");
    std::mt19937 rng(9);
    std::string garbage(1024, '\0');
    for (char &c : garbage)
        c = static_cast<char>(rng() % 255 + 1);
    garbage[0] = '\x02';
    check(garbage, "unexpected header line");
    expectInputError([&] { ag::loadMovingAIMap(dir.file("none.map")); }, "none.map", "not found");
}

TEST(MapIoHostile, CorruptMovingAIScen)
{
    TempDir dir;
    const std::string p = dir.file("bad.scen");
    auto check = [&](const std::string &text, const std::string &hint) {
        writeBytes(p, text);
        expectInputError([&] { ag::loadMovingAIScen(p); }, p, hint);
    };
    const std::string v = "version 1\n";
    check("", "empty");
    check("version 2\n", "version 1");
    check("0\ta.map\t4\t4\t0\t0\t1\t1\t1.0\n", "version");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\n", "9 fields");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\t1.0\textra\n", "found 10");
    check(v + "0\ta.map\tfour\t4\t0\t0\t1\t1\t1.0\n", "map width: expected an integer");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\tlong\n", "optimal length");
    check(v + "0\ta.map\t-4\t4\t0\t0\t1\t1\t1.0\n", "negative");
    check(v + "-1\ta.map\t4\t4\t0\t0\t1\t1\t1.0\n", "negative");
    check(v + "0\ta.map\t4\t4\t0\t-1\t1\t1\t1.0\n", "outside");
    check(v + "0\ta.map\t4\t4\t0\t0\t4\t1\t1.0\n", "outside");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\tnan\n", "nan");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\t-2\n", "negative");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\t1.0\n0\ta.map\t4\t4\t0\t0\t1\n", "line 3");
    check(v + "0\ta.map\t4\t4\t0\t0\t1\t1\t1e999\n", "optimal length");
    std::string garbage(512, '\0');
    std::mt19937 rng(2);
    for (char &c : garbage)
        c = static_cast<char>(rng());
    check(garbage, "version");

    // Writing an invalid entry fails and writes nothing.
    ag::ScenarioEntry e;
    e.map = "has space.map";
    e.mapWidth = e.mapHeight = 4;
    const std::string out = dir.file("out.scen");
    expectInputError([&] { ag::saveMovingAIScen({e}, out); }, out, "whitespace");
    EXPECT_FALSE(fs::exists(out));
}

TEST(MapIoHostile, LoadAnyMapUnknownExtension)
{
    TempDir dir;
    writeBytes(dir.file("m.txt"), "hello");
    expectInputError([&] { ag::loadAnyMap(dir.file("m.txt")); }, "m.txt", "extension");
    expectInputError([&] { ag::loadAnyMap(dir.file("noext")); }, "noext", "extension");
    writeBytes(dir.file("M.MAP"), "type octile\nheight 1\nwidth 2\nmap\n.@\n");
    EXPECT_EQ(ag::loadAnyMap(dir.file("M.MAP")).countOccupied(), 1u);
}

// ------------------------------------------------------------------------------------------------
// Atomic writes

TEST(MapIoAtomic, WritesReplacesAndLeavesNoTemporaryFile)
{
    TempDir dir;
    const std::string p = dir.file("out.bin");
    const std::string bytes("a\0b\nc", 5);
    avin::writeFileAtomic(p, bytes);
    EXPECT_EQ(readBytes(p), bytes);
    avin::writeFileAtomic(p, "second");
    EXPECT_EQ(readBytes(p), "second");
    avin::writeFileAtomic(p, "");
    EXPECT_EQ(readBytes(p), "");
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.bin"});
}

TEST(MapIoAtomic, FailureThrowsAndCreatesNothing)
{
    TempDir dir;
    const std::string missing = dir.file("no_such_dir/out.bin");
    try
    {
        avin::writeFileAtomic(missing, "data");
        ADD_FAILURE() << "no exception";
    }
    catch (const avin::Error &e)
    {
        EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(dir.entries().empty());

    // Target is a directory: the rename fails, the temporary file is removed, the directory stays.
    fs::create_directory(dir.file("adir"));
    EXPECT_THROW(avin::writeFileAtomic(dir.file("adir"), "data"), avin::Error);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"adir"});
    EXPECT_TRUE(fs::is_directory(dir.file("adir")));

    // The writers pass failures on and leave nothing behind.
    OccupancyGrid g(2, 2);
    EXPECT_THROW(ag::saveMapServer(g, dir.file("no_such_dir/m.yaml")), avin::Error);
    EXPECT_THROW(ag::saveMovingAIMap(g, dir.file("no_such_dir/m.map")), avin::Error);
    EXPECT_THROW(ag::saveMovingAIScen({}, dir.file("no_such_dir/m.scen")), avin::Error);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"adir"});
}
