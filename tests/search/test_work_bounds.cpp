// Work is bounded before it starts: absurd lattices and datasets are refused up front with a clear
// InputError, and the whole-map Dijkstra field of the 2D rollout polls the termination condition.
#include <gtest/gtest.h>

#include <string>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/grid/footprint.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

using avin::InputError;
namespace as = avin::search;

TEST(WorkBounds, LatticeMemoryIsCheckedBeforeTheLatticeIsBuilt)
{
    // 4000 x 4000 x 16 states at 24 bytes: ~5.7 GiB, above the 4 GiB default.
    try
    {
        as::checkLatticeMemory(4000, 4000, 16, 0.2);
        ADD_FAILURE() << "accepted";
    }
    catch (const InputError &e)
    {
        const std::string m = e.what();
        EXPECT_NE(m.find("4000 x 4000"), std::string::npos) << m;
        EXPECT_NE(m.find("256000000 lattice states"), std::string::npos) << m;
    }
    EXPECT_NO_THROW(as::checkLatticeMemory(1000, 1000, 16, 0.2));  // 366 MiB
    EXPECT_THROW(as::checkLatticeMemory(1000, 1000, 16, 0.2, 100u << 20), InputError);
    // The environment applies it with its own limit.
    const avin::grid::OccupancyGrid map(64, 64, 0.2);
    auto geom = std::make_shared<as::SE2LatticeGeometry>(avin::grid::Footprint::centauro(), 0.2, 16);
    EXPECT_NO_THROW(as::SE2LatticeEnvironment(map, geom));
    EXPECT_THROW(as::SE2LatticeEnvironment(map, geom, 64 * 64 * 16 * 24 - 1), InputError);
}

TEST(WorkBounds, DatasetMemoryIsEstimatedAndBounded)
{
    avin::data::GenerateOptions o;
    o.size = 1024;
    o.numEnvironments = 100000;
    EXPECT_GT(avin::data::estimateDatasetBytes(o), std::uint64_t(100) << 30);
    EXPECT_THROW(avin::data::validateGenerateOptions(o), InputError);
    EXPECT_THROW(avin::data::generateDataset(o), InputError);
    o.size = 16;
    o.numEnvironments = 4;
    EXPECT_NO_THROW(avin::data::validateGenerateOptions(o));
    o.memoryLimitBytes = avin::data::estimateDatasetBytes(o) - 1;
    EXPECT_THROW(avin::data::validateGenerateOptions(o), InputError);
    // The estimate grows with what is stored: maps (quadratic in the side) and paths (linear).
    avin::data::GenerateOptions a, b = a;
    b.size = 2 * a.size;
    EXPECT_GT(avin::data::estimateDatasetBytes(b), 2 * avin::data::estimateDatasetBytes(a));
}

TEST(WorkBounds, CostToGoFieldStopsWithTheTerminationCondition)
{
    const avin::grid::OccupancyGrid map(512, 512, 1.0);
    const as::Grid2DEnvironment env(map);
    int polls = 0;
    const auto field = as::costToGoField2D(env, 5, 5, [&] { return ++polls >= 3; });
    EXPECT_TRUE(field.empty());
    EXPECT_EQ(polls, 3);
    const auto full = as::costToGoField2D(env, 5, 5, [] { return false; });
    ASSERT_EQ(full.size(), 512u * 512u);
    EXPECT_DOUBLE_EQ(full[env.stateId(5, 5)], 0.0);
    EXPECT_EQ(full, as::costToGoField2D(env, 5, 5));
}
