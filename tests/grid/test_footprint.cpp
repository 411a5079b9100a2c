#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "avin/grid/error.h"
#include "avin/grid/footprint.h"
#include "avin/grid/generators.h"
#include "avin/search/se2_lattice.h"

using namespace avin;
using namespace avin::grid;

namespace
{
    std::string writeTemp(const std::string &name, const std::string &text)
    {
        const auto path = (std::filesystem::temp_directory_path() / ("avin_fp_" + name)).string();
        std::ofstream(path) << text;
        return path;
    }
}  // namespace

TEST(Footprint, CentauroWheelsLieInOneCellAtEveryHeading)
{
    // The geometry claim: at every lattice pose each 0.03 m wheel box lies inside the cell that
    // contains its centre, so the pose check is "the four wheel-centre cells are free".
    const Footprint fp = Footprint::centauro();
    for (int h = 0; h < 16; ++h)
    {
        const double th = h * 2 * M_PI / 16;
        const auto cells = fp.coveredCells(0.5, 0.5, th, 0.2);
        ASSERT_EQ(cells.size(), 4u) << "heading " << h;
        for (const auto &w : fp.wheels())
        {
            const double wx = 0.5 + (std::cos(th) * w.x - std::sin(th) * w.y) / 0.2;
            const double wy = 0.5 + (std::sin(th) * w.x + std::cos(th) * w.y) / 0.2;
            const CellOffset c{static_cast<int>(std::floor(wx)), static_cast<int>(std::floor(wy))};
            EXPECT_NE(std::find(cells.begin(), cells.end(), c), cells.end()) << "heading " << h;
            // Distance of the wheel centre to the nearest cell boundary, in metres.
            const double fx = wx - std::floor(wx), fy = wy - std::floor(wy);
            const double d = std::min({fx, 1 - fx, fy, 1 - fy}) * 0.2;
            EXPECT_GT(d, 0.0226 - 1e-4);
        }
    }
    EXPECT_NEAR(fp.wheelRadius(), std::sqrt(0.32), 1e-12);
}

TEST(Footprint, BoxOverlapIsSeparatingAxisExact)
{
    // Axis-aligned unit box centred in a cell overlaps only that cell... shrunk a hair.
    EXPECT_TRUE(boxOverlapsCell(0.5, 0.5, 0.49, 0.49, 0.0, 0, 0));
    EXPECT_FALSE(boxOverlapsCell(0.5, 0.5, 0.49, 0.49, 0.0, 1, 0));
    // Touching an edge only is not an overlap.
    EXPECT_FALSE(boxOverlapsCell(0.5, 0.5, 0.5, 0.5, 0.0, 1, 0));
    // A thin diagonal band clipping the corner of cell (0,0) with no corner of its own inside it.
    EXPECT_TRUE(boxOverlapsCell(0.975, 0.975, 0.12, 0.01, -M_PI / 4, 0, 0));
    // The same band moved outward no longer touches the cell.
    EXPECT_FALSE(boxOverlapsCell(1.06, 1.06, 0.12, 0.01, -M_PI / 4, 0, 0));
}

TEST(Footprint, YamlRoundTripAndBundledFile)
{
    const Footprint a = Footprint::loadYaml(AVIN_SOURCE_DIR "/maps/centauro.yaml");
    ASSERT_EQ(a.wheels().size(), 4u);
    EXPECT_DOUBLE_EQ(a.wheelRadius(), Footprint::centauro().wheelRadius());
    const auto path = (std::filesystem::temp_directory_path() / "avin_fp_roundtrip.yaml").string();
    a.saveYaml(path);
    const Footprint b = Footprint::loadYaml(path);
    ASSERT_EQ(b.wheels().size(), 4u);
    for (std::size_t i = 0; i < 4; ++i)
    {
        EXPECT_DOUBLE_EQ(a.wheels()[i].x, b.wheels()[i].x);
        EXPECT_DOUBLE_EQ(a.wheels()[i].width, b.wheels()[i].width);
    }
}

TEST(Footprint, BadYamlIsRejectedWithFieldName)
{
    const std::pair<const char *, const char *> cases[] = {
        {"nowheels", "name: x\n"},
        {"emptylist", "wheels: []\n"},
        {"notanumber", "wheels:\n  - {x: a, y: 0, length: 0.1, width: 0.1}\n"},
        {"nan", "wheels:\n  - {x: .nan, y: 0, length: 0.1, width: 0.1}\n"},
        {"negative", "wheels:\n  - {x: 0, y: 0, length: -0.1, width: 0.1}\n"},
        {"missingwidth", "wheels:\n  - {x: 0, y: 0, length: 0.1}\n"},
        {"unknownkey", "wheels:\n  - {x: 0, y: 0, length: 0.1, width: 0.1, z: 3}\n"},
        {"huge", "wheels:\n  - {x: 1e9, y: 0, length: 0.1, width: 0.1}\n"},
        {"syntax", "wheels: [ {x: 0\n"},
        {"binary", "\x01\x02\xff\xfe\x00garbage"},
    };
    for (const auto &[name, text] : cases)
    {
        const auto path = writeTemp(std::string(name) + ".yaml", text);
        try
        {
            Footprint::loadYaml(path);
            ADD_FAILURE() << name << ": accepted";
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << name << ": " << e.what();
        }
    }
    EXPECT_THROW(Footprint::loadYaml("/nonexistent/fp.yaml"), InputError);
}

TEST(Generators, SameSeedSameBytesDifferentSeedDifferentMap)
{
    const auto p = RandomRectanglesParams::gridWorld(32);
    EXPECT_EQ(generateRandomRectangles(32, p, 7), generateRandomRectangles(32, p, 7));
    EXPECT_FALSE(generateRandomRectangles(32, p, 7) == generateRandomRectangles(32, p, 8));
    EXPECT_EQ(generateMaze(32, 1, 3), generateMaze(32, 1, 3));
    EXPECT_FALSE(generateMaze(32, 1, 3) == generateMaze(32, 1, 4));
}

namespace
{
    /** Number of 4-connected components of free cells. */
    int freeComponents(const avin::grid::OccupancyGrid &m)
    {
        const int w = m.width(), h = m.height();
        std::vector<char> seen(static_cast<std::size_t>(w) * h, 0);
        int comps = 0;
        for (int s = 0; s < w * h; ++s)
        {
            if (!m.isFree(s % w, s / w) || seen[s])
                continue;
            ++comps;
            std::vector<int> st{s};
            seen[s] = 1;
            while (!st.empty())
            {
                const int c = st.back();
                st.pop_back();
                const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
                for (auto &d : nb)
                {
                    const int nx = c % w + d[0], ny = c / w + d[1];
                    if (m.isFree(nx, ny) && !seen[ny * w + nx])
                    {
                        seen[ny * w + nx] = 1;
                        st.push_back(ny * w + nx);
                    }
                }
            }
        }
        return comps;
    }
}  // namespace

TEST(Generators, RoomsAreOneConnectedBuildingAndClutterKeepsItsBorderFree)
{
    EXPECT_EQ(generateRooms(128, 5), generateRooms(128, 5));
    EXPECT_FALSE(generateRooms(128, 5) == generateRooms(128, 6));
    EXPECT_EQ(generateClutter(128, 5), generateClutter(128, 5));
    for (std::uint64_t seed = 0; seed < 4; ++seed)
    {
        const auto rooms = generateRooms(160, seed);
        // Walls on the border, rooms and doors inside: the free cells form one building (the door
        // spanning tree), and furniture never plugs a door.
        for (int i = 0; i < 160; ++i)
        {
            ASSERT_FALSE(rooms.isFree(i, 0));
            ASSERT_FALSE(rooms.isFree(0, i));
            ASSERT_FALSE(rooms.isFree(i, 159));
            ASSERT_FALSE(rooms.isFree(159, i));
        }
        EXPECT_EQ(freeComponents(rooms), 1) << "seed " << seed;
        const double density = rooms.countOccupied() / (160.0 * 160.0);
        EXPECT_GT(density, 0.05);
        EXPECT_LT(density, 0.4);
        const auto clutter = generateClutter(160, seed);
        for (int i = 0; i < 160; ++i)
            ASSERT_TRUE(clutter.isFree(i, 1) && clutter.isFree(1, i) && clutter.isFree(i, 158) && clutter.isFree(158, i));
        EXPECT_NEAR(clutter.countOccupied() / (160.0 * 160.0), 0.12, 0.08) << "seed " << seed;
    }
    EXPECT_THROW(generateRooms(20, 1), avin::InputError);
}

TEST(Generators, DensityMatchesTheDocumentedDistributions)
{
    double grid = 0, se2 = 0;
    const int n = 200;
    for (int i = 0; i < n; ++i)
    {
        grid += generateRandomRectangles(32, RandomRectanglesParams::gridWorld(32), i).countOccupied() / 1024.0;
        se2 += generateRandomRectangles(32, RandomRectanglesParams::se2World(32), i).countOccupied() / 1024.0;
    }
    // Authors: ~0.206 inside the 2D planning window and ~0.065 in 3D (authors-code.md §5).
    EXPECT_NEAR(grid / n, 0.2, 0.04);
    EXPECT_NEAR(se2 / n, 0.065, 0.03);
}

TEST(Generators, MazeIsPerfectAndCentreIsFree)
{
    for (int w : {1, 2})
        for (std::uint64_t seed = 0; seed < 5; ++seed)
        {
            const auto m = generateMaze(32, w, seed);
            ASSERT_TRUE(m.isFree(16, 16));
            // A perfect maze's free cells form a tree of corridor cells: count 4-connected components
            // of free cells (must be 1) and check no 2x2 block of free cells exists for width 1.
            std::vector<int> comp(1024, -1);
            int comps = 0;
            for (int s = 0; s < 1024; ++s)
            {
                if (!m.isFree(s % 32, s / 32) || comp[s] >= 0)
                    continue;
                std::vector<int> st{s};
                comp[s] = comps;
                while (!st.empty())
                {
                    const int c = st.back();
                    st.pop_back();
                    const int x = c % 32, y = c / 32;
                    const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
                    for (auto &d : nb)
                    {
                        const int nx = x + d[0], ny = y + d[1];
                        if (m.isFree(nx, ny) && comp[ny * 32 + nx] < 0)
                        {
                            comp[ny * 32 + nx] = comps;
                            st.push_back(ny * 32 + nx);
                        }
                    }
                }
                ++comps;
            }
            EXPECT_EQ(comps, 1) << "width " << w << " seed " << seed;
            if (w == 1)
            {
                for (int y = 0; y + 1 < 32; ++y)
                    for (int x = 0; x + 1 < 32; ++x)
                    {
                        EXPECT_FALSE(m.isFree(x, y) && m.isFree(x + 1, y) && m.isFree(x, y + 1) && m.isFree(x + 1, y + 1));
                    }
            }
        }
}

TEST(OccupancyGrid, ResampleIsConservative)
{
    OccupancyGrid g(10, 10, 0.05);
    g.set(3, 7, true);
    const auto c = g.resampled(0.2);  // 4x4 fine cells per coarse cell, 10 -> 3 cells
    ASSERT_EQ(c.width(), 3);
    EXPECT_TRUE(c.occupied(0, 1));
    EXPECT_EQ(c.countOccupied(), 1u + 3u + 2u);  // the obstacle + the partial last row/column (outside = occupied)
    EXPECT_THROW(OccupancyGrid(0, 5), InputError);
    EXPECT_THROW(OccupancyGrid(5, 5, -1.0), InputError);
    EXPECT_THROW(OccupancyGrid(5, 5, std::nan("")), InputError);
}

TEST(OccupancyGrid, AsciiRoundTripKeepsOrientation)
{
    const auto g = OccupancyGrid::fromAscii("#..\n...\n..#\n");
    EXPECT_TRUE(g.occupied(0, 2));  // top-left char is the top row
    EXPECT_TRUE(g.occupied(2, 0));
    EXPECT_FALSE(g.occupied(1, 1));
    EXPECT_EQ(g.toAscii(), "#..\n...\n..#\n");
}
