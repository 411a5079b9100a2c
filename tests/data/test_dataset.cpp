#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

using namespace avin;
using namespace avin::data;

namespace
{
    std::string tempPath(const std::string &name)
    {
        return (std::filesystem::temp_directory_path() / ("avin_ds_" + name)).string();
    }
    std::string readAll(const std::string &p)
    {
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }
    void writeAll(const std::string &p, const std::string &s)
    {
        std::ofstream(p, std::ios::binary) << s;
    }
    /** loadDataset(@p path) must throw an InputError that names the file and contains @p hint. */
    void expectLoadRejected(const std::string &path, const std::string &hint, const char *label)
    {
        try
        {
            loadDataset(path);
            ADD_FAILURE() << label << ": accepted";
        }
        catch (const InputError &e)
        {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << label << ": " << msg;
            EXPECT_NE(msg.find(hint), std::string::npos) << label << ": " << msg;
        }
    }

    GenerateOptions small(DatasetKind k, int envs = 12, int threads = 1)
    {
        GenerateOptions o;
        o.kind = k;
        o.size = 16;
        o.numEnvironments = envs;
        o.seed = 42;
        o.threads = threads;
        return o;
    }
}  // namespace

TEST(Dataset, FollowsThePaperProtocol)
{
    for (auto kind : {DatasetKind::Grid2D, DatasetKind::Maze2D, DatasetKind::SE2})
    {
        const auto ds = generateDataset(small(kind));
        ASSERT_EQ(ds.environments.size(), 12u);
        for (const auto &e : ds.environments)
        {
            EXPECT_EQ(e.start.x, 8);
            EXPECT_EQ(e.start.y, 8);
            ASSERT_EQ(e.tasks.size(), 7u);
            for (const auto &t : e.tasks)
            {
                ASSERT_GE(t.path.size(), 2u);
                EXPECT_EQ(t.path.front(), e.start);
                EXPECT_EQ(t.path.back(), t.goal);
                const double turn = kind == DatasetKind::SE2 ? std::sqrt(8.0) * 2 * M_PI / 16 : 0.0;
                EXPECT_NEAR(pathCost(t.path, kind, ds.numHeadings, turn), t.cost, 1e-9);
            }
        }
    }
}

TEST(Dataset, ExpertPathsAreOptimalAndValid)
{
    const auto ds = generateDataset(small(DatasetKind::SE2, 4));
    auto geom = std::make_shared<search::SE2LatticeGeometry>(grid::Footprint::centauro(), 0.2, 16);
    for (const auto &e : ds.environments)
    {
        const search::SE2LatticeEnvironment lat(e.map, geom);
        for (const auto &t : e.tasks)
        {
            const auto actions = pathActions(t.path, DatasetKind::SE2, 16);
            for (std::size_t i = 0; i < actions.size(); ++i)
                EXPECT_TRUE(lat.motionValid(t.path[i].x, t.path[i].y, t.path[i].h, actions[i]));
            search::AStar<search::SE2LatticeEnvironment> astar(lat);
            const search::SE2Heuristic h(lat, t.goal.x, t.goal.y, t.goal.h, search::SE2Heuristic::Kind::OctileTurn);
            const auto r = astar.solve(lat.stateId(e.start.x, e.start.y, e.start.h), lat.stateId(t.goal.x, t.goal.y, t.goal.h), h);
            ASSERT_TRUE(r.found);
            EXPECT_NEAR(r.cost, t.cost, 1e-9);
        }
    }
}

TEST(Dataset, DeterministicWhateverTheThreadCount)
{
    for (auto kind : {DatasetKind::Grid2D, DatasetKind::SE2})
    {
        const auto p1 = tempPath("det1.avds"), p2 = tempPath("det2.avds");
        saveDataset(generateDataset(small(kind, 10, 1)), p1);
        saveDataset(generateDataset(small(kind, 10, 3)), p2);
        EXPECT_EQ(readAll(p1), readAll(p2));
        auto other = small(kind, 10, 1);
        other.seed = 43;
        saveDataset(generateDataset(other), p2);
        EXPECT_NE(readAll(p1), readAll(p2));
    }
}

TEST(Dataset, RoundTripIsExact)
{
    const auto ds = generateDataset(small(DatasetKind::SE2, 5));
    const auto p = tempPath("rt.avds");
    saveDataset(ds, p);
    const auto back = loadDataset(p);
    EXPECT_EQ(back.kind, ds.kind);
    EXPECT_EQ(back.size, ds.size);
    EXPECT_EQ(back.seed, ds.seed);
    EXPECT_EQ(back.footprint, "centauro");
    ASSERT_EQ(back.environments.size(), ds.environments.size());
    for (std::size_t i = 0; i < ds.environments.size(); ++i)
    {
        EXPECT_EQ(back.environments[i].map.data(), ds.environments[i].map.data());
        EXPECT_EQ(back.environments[i].start, ds.environments[i].start);
        ASSERT_EQ(back.environments[i].tasks.size(), ds.environments[i].tasks.size());
        for (std::size_t t = 0; t < ds.environments[i].tasks.size(); ++t)
        {
            EXPECT_EQ(back.environments[i].tasks[t].path, ds.environments[i].tasks[t].path);
            EXPECT_EQ(back.environments[i].tasks[t].cost, ds.environments[i].tasks[t].cost);
        }
    }
}

TEST(Dataset, CorruptedTruncatedAndForeignFilesAreRejected)
{
    const auto p = tempPath("good.avds");
    saveDataset(generateDataset(small(DatasetKind::Grid2D, 3)), p);
    const std::string good = readAll(p);
    auto expectRejected = [&](const std::string &bytes, const std::string &hint, const char *label) {
        const auto bad = tempPath("bad.avds");
        writeAll(bad, bytes);
        expectLoadRejected(bad, hint, label);
    };
    expectRejected("", "not an AVIN dataset", "empty");
    expectRejected("P5\n32 32\n255\n", "not an AVIN dataset", "foreign");
    expectRejected(good.substr(0, good.size() / 2), "checksum", "truncated");
    expectRejected(good.substr(0, 12), "truncated", "header only");
    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 0x10;
    expectRejected(flipped, "checksum", "bit flip");
    std::string version = good;
    version[8] = 9;
    expectRejected(version, "version", "future version");
    EXPECT_THROW(loadDataset("/nonexistent/x.avds"), InputError);
}

TEST(Dataset, InconsistentContentWithValidChecksumIsRejected)
{
    // A hostile file can carry a correct checksum: the loader must still validate the content.
    auto ds = generateDataset(small(DatasetKind::Grid2D, 2));
    ds.environments[1].tasks[0].path[1].x += 5;  // not one move apart any more
    const auto p = tempPath("inconsistent.avds");
    saveDataset(ds, p);
    expectLoadRejected(p, "not one action apart", "inconsistent path");
}

TEST(Dataset, CornerCuttingIsA2DExpertOptionThatTravelsInTheFile)
{
    auto o = small(DatasetKind::Grid2D, 30);
    o.cornerCutting = true;
    const auto ds = generateDataset(o);
    EXPECT_TRUE(ds.cornerCutting);
    int cuts = 0;
    for (const auto &e : ds.environments)
    {
        const search::Grid2DEnvironment cutting(e.map, true);
        search::AStar<search::Grid2DEnvironment> astar(cutting);
        for (const auto &t : e.tasks)
        {
            // Optimal under the corner-cutting rule (an independent A*), and some paths use it.
            const auto r = astar.solve(cutting.stateId(e.start.x, e.start.y), cutting.stateId(t.goal.x, t.goal.y),
                                       search::OctileHeuristic2D{&cutting, t.goal.x, t.goal.y});
            ASSERT_TRUE(r.found);
            EXPECT_NEAR(r.cost, t.cost, 1e-9);
            for (std::size_t i = 0; i + 1 < t.path.size(); ++i)
            {
                const auto &p = t.path[i], &q = t.path[i + 1];
                EXPECT_FALSE(e.map.occupied(q.x, q.y));
                if (p.x != q.x && p.y != q.y && (e.map.occupied(q.x, p.y) || e.map.occupied(p.x, q.y)))
                    ++cuts;
            }
        }
    }
    EXPECT_GT(cuts, 0);

    // The flag survives the file; files without it (all earlier ones) read as "no corner cutting".
    const auto p = tempPath("cc.avds");
    saveDataset(ds, p);
    EXPECT_TRUE(loadDataset(p).cornerCutting);
    const auto plain = tempPath("nocc.avds");
    saveDataset(generateDataset(small(DatasetKind::Grid2D, 2)), plain);
    const std::string bytes = readAll(plain);
    EXPECT_EQ(bytes[14], 0);
    EXPECT_EQ(bytes[15], 0);
    EXPECT_FALSE(loadDataset(plain).cornerCutting);

    // Unknown flag bits (with a valid checksum, as a hostile file would have) are refused.
    std::string hostile = bytes;
    hostile[14] = 2;
    std::uint64_t h = 1469598103934665603ULL;
    for (std::size_t i = 0; i + 8 < hostile.size(); ++i)
        h = (h ^ static_cast<unsigned char>(hostile[i])) * 1099511628211ULL;
    std::memcpy(&hostile[hostile.size() - 8], &h, 8);
    writeAll(plain, hostile);
    expectLoadRejected(plain, "flags", "unknown flag bits");

    // SE(2) checks the swept footprint: corner cutting does not apply there.
    auto se2 = small(DatasetKind::SE2, 1);
    se2.cornerCutting = true;
    EXPECT_THROW(generateDataset(se2), InputError);
}

TEST(Dataset, KindNamesParse)
{
    EXPECT_EQ(parseKind("maze2d"), DatasetKind::Maze2D);
    EXPECT_THROW(parseKind("maze3d"), InputError);
}
