// ValueCalibration and ValueMap: monotone fits, round trips, hostile calibration files, query errors,
// tiling, and the value map as a heuristic in avin::search's A*.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"

using namespace avin;
using namespace avin::learning;

namespace
{
    const data::Dataset &smallDataset()
    {
        static const data::Dataset ds = [] {
            data::GenerateOptions g;
            g.size = 16;
            g.numEnvironments = 12;
            g.seed = 5;
            g.threads = 1;
            return data::generateDataset(g);
        }();
        return ds;
    }
    const Model &smallModel()
    {
        static const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::AVIN2D, 16), 7);
        return m;
    }
    const ValueCalibration &smallCalibration()
    {
        static const ValueCalibration c = ValueCalibration::fit(smallModel(), smallDataset(), 12, 16);
        return c;
    }
    std::string tempPath(const std::string &name)
    {
        return (std::filesystem::temp_directory_path() / ("avin_value_map_" + name)).string();
    }
}  // namespace

TEST(ValueCalibration, CurvesAreMonotoneAndRoundTrip)
{
    const auto &cal = smallCalibration();
    ASSERT_EQ(cal.levels(), 3);
    for (int l = 0; l < cal.levels(); ++l)
    {
        const auto &c = cal.curve(l);
        ASSERT_FALSE(c.value.empty());
        bool up = false, down = false;
        for (std::size_t i = 1; i < c.value.size(); ++i)
        {
            EXPECT_GT(c.value[i], c.value[i - 1]);
            up = up || c.cost[i] > c.cost[i - 1] + 1e-9;
            down = down || c.cost[i] < c.cost[i - 1] - 1e-9;
        }
        EXPECT_FALSE(up && down) << "level " << l << " is not monotone";
        // clamped at the ends, interpolated between knots
        EXPECT_DOUBLE_EQ(cal.apply(l, c.value.front() - 100), c.cost.front());
        EXPECT_DOUBLE_EQ(cal.apply(l, c.value.back() + 100), c.cost.back());
    }
    EXPECT_GT(cal.fitStats().samples, 1000u);
    const std::string path = tempPath("roundtrip.json");
    cal.save(path);
    const auto back = ValueCalibration::load(path);
    ASSERT_EQ(back.levels(), cal.levels());
    for (int l = 0; l < cal.levels(); ++l)
        for (const double v : {-1.0, 0.0, 0.37, 2.5})
            EXPECT_DOUBLE_EQ(back.apply(l, v), cal.apply(l, v));
    EXPECT_NO_THROW(back.checkModel(smallModel(), path));
    // bound to one model file by its digest
    const std::string modelA = tempPath("a.pt"), modelB = tempPath("b.pt");
    smallModel().save(modelA);
    Model::create(NetworkConfig::defaults(NetworkConfig::Arch::AVIN2D, 16), 8).save(modelB);
    auto bound = cal;
    bound.setModelDigest(ValueCalibration::fileDigest(modelA));
    bound.save(path);
    const auto boundBack = ValueCalibration::load(path);
    EXPECT_EQ(boundBack.modelDigest(), bound.modelDigest());
    EXPECT_NO_THROW(boundBack.checkModelFile(modelA, path));
    EXPECT_THROW(boundBack.checkModelFile(modelB, path), InputError);
    for (const auto &f : {path, modelA, modelB})
        std::filesystem::remove(f);
}

TEST(ValueCalibration, FitReducesErrorAgainstAConstantEstimate)
{
    // The monotone fit can only do better than the best constant (the mean cost) on its own data.
    const auto &cal = smallCalibration();
    double mean = 0, sq = 0;
    std::size_t n = 0;
    const auto &ds = smallDataset();
    for (const auto &env : ds.environments)
    {
        const search::Grid2DEnvironment grid(env.map);
        for (const auto &t : env.tasks)
        {
            const auto field = search::costToGoField2D(grid, t.path.back().x, t.path.back().y);
            for (const double c : field)
                if (std::isfinite(c))
                {
                    mean += c;
                    sq += c * c;
                    ++n;
                }
        }
    }
    mean /= static_cast<double>(n);
    const double constantRmse = std::sqrt(sq / static_cast<double>(n) - mean * mean);
    EXPECT_LT(cal.fitStats().rmse, constantRmse);
}

TEST(ValueCalibration, HostileFilesAreRejectedWithTheirName)
{
    const std::string good = R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[0,1],"cost":[5,2]}]})";
    EXPECT_NO_THROW(ValueCalibration::parse(good, "good.json"));
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"", "not a JSON object"},
        {"[1,2]", "not a JSON object"},
        {R"({"format":"other","architecture":"x","levels":[]})", "format"},
        {R"({"format":"avin-value-calibration-1","levels":[{"value":[0],"cost":[1]}]})", "architecture"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[]})", "levels"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[0,1],"cost":[1]}]})", "same"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[1,0],"cost":[5,2]}]})", "increasing"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[0,1,2],"cost":[2,5,1]}]})", "monotone"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[0,1],"cost":[-1,-2]}]})", "negative"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[0,"a"],"cost":[5,2]}]})", "not a number"},
        {R"({"format":"avin-value-calibration-1","architecture":"x","levels":[{"value":[0,1],"cost":[5,2]}])", "not a JSON"},
    };
    for (const auto &[text, expect] : bad)
    {
        try
        {
            ValueCalibration::parse(text, "hostile.json");
            ADD_FAILURE() << "accepted: " << text;
        }
        catch (const InputError &e)
        {
            const std::string what = e.what();
            EXPECT_NE(what.find("hostile.json"), std::string::npos) << what;
            EXPECT_NE(what.find(expect), std::string::npos) << what << " (expected '" << expect << "')";
        }
    }
    EXPECT_THROW(ValueCalibration::load(tempPath("missing.json")), InputError);
    // a calibration of another architecture is refused on use
    const auto other = ValueCalibration::parse(good, "good.json");
    EXPECT_THROW(other.checkModel(smallModel(), "good.json"), InputError);
    const auto &env = smallDataset().environments[0];
    EXPECT_THROW(ValueMap(smallModel(), other, env.map, env.start, env.tasks[0].path.back()), InputError);
}

TEST(ValueMap, FieldCoverageQueryErrorsAndAStar)
{
    const auto &ds = smallDataset();
    const auto &env = ds.environments[1];
    const auto goal = env.tasks[0].path.back();
    const ValueMap vm(smallModel(), smallCalibration(), env.map, env.start, goal);
    EXPECT_EQ(vm.networkCalls(), 1);
    EXPECT_EQ(vm.costToGo(goal.x, goal.y), 0.0);
    const search::Grid2DEnvironment grid(env.map);
    const auto exact = search::costToGoField2D(grid, goal.x, goal.y);
    for (int y = 0; y < env.map.height(); ++y)
        for (int x = 0; x < env.map.width(); ++x)
        {
            const double e = exact[static_cast<std::size_t>(y) * env.map.width() + x];
            EXPECT_EQ(std::isfinite(vm.costToGo(x, y)), std::isfinite(e)) << x << "," << y;
            if (std::isfinite(e))
            {
                EXPECT_GE(vm.costToGo(x, y), 0.0);
                EXPECT_TRUE(vm.covered(x, y));  // a 16 x 16 window centred on the start covers the 16 x 16 map
            }
        }
    // as a heuristic in A*: a valid path, no cheaper than the optimum
    search::AStar<search::Grid2DEnvironment> astar(grid);
    const int s = grid.stateId(env.start.x, env.start.y), t = grid.stateId(goal.x, goal.y);
    const auto guided = astar.solve(s, t, ValueMapHeuristic2D{&vm});
    const auto optimal = astar.solve(s, t, search::ZeroHeuristic{});
    ASSERT_TRUE(guided.found);
    EXPECT_GE(guided.cost, optimal.cost - 1e-9);
    EXPECT_EQ(guided.path.front(), s);
    EXPECT_EQ(guided.path.back(), t);

    // query errors
    EXPECT_THROW(ValueMap(smallModel(), smallCalibration(), env.map, {-1, 0, 0}, goal), QueryError);
    EXPECT_THROW(ValueMap(smallModel(), smallCalibration(), env.map, env.start, {99, 0, 0}), QueryError);
    data::Pose blocked{0, 0, 0};
    bool found = false;
    for (int y = 0; y < env.map.height() && !found; ++y)
        for (int x = 0; x < env.map.width() && !found; ++x)
            if (env.map.occupied(x, y))
            {
                blocked = {x, y, 0};
                found = true;
            }
    ASSERT_TRUE(found);
    EXPECT_THROW(ValueMap(smallModel(), smallCalibration(), env.map, env.start, blocked), QueryError);
    ValueMap::Options bad;
    bad.maxNetworkCalls = 0;
    EXPECT_THROW(ValueMap(smallModel(), smallCalibration(), env.map, env.start, goal, bad), InputError);
}

TEST(ValueMap, TilesAlongThePathCoverLargeMaps)
{
    // A 64 x 64 open map, goal far from the start: one call covers the 16 x 16 window around the start,
    // more calls add windows along the shortest path; outside coverage the octile distance answers.
    const grid::OccupancyGrid map(64, 64);
    const data::Pose start{4, 4, 0}, goal{60, 60, 0};
    const ValueMap one(smallModel(), smallCalibration(), map, start, goal);
    ValueMap::Options o;
    o.maxNetworkCalls = 4;
    const ValueMap four(smallModel(), smallCalibration(), map, start, goal, o);
    EXPECT_EQ(one.networkCalls(), 1);
    EXPECT_EQ(four.networkCalls(), 4);
    int coveredOne = 0, coveredFour = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
        {
            coveredOne += one.covered(x, y);
            coveredFour += four.covered(x, y);
        }
    EXPECT_GT(coveredFour, coveredOne);
    EXPECT_FALSE(one.covered(40, 40));
    EXPECT_DOUBLE_EQ(one.costToGo(40, 40), search::octileDistance(40 - 60, 40 - 60));
}
