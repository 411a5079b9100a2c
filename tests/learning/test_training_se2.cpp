// AVIN-SE2 through the trainer and the evaluator: a tiny SE(2) run trains, validates, saves a model
// that loads and evaluates with turns (lattice motion checks); datasets that do not fit the network
// are refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/learning/evaluator.h"
#include "avin/learning/model.h"
#include "avin/learning/trainer.h"
#include "model_impl.h"

using namespace avin;
using namespace avin::learning;

namespace
{
    std::filesystem::path se2Dir()
    {
        const auto d = std::filesystem::temp_directory_path() / "avin_training_se2_test";
        std::filesystem::create_directories(d);
        return d;
    }
    const std::string &se2Data()
    {
        static const std::string path = [] {
            data::GenerateOptions g;
            g.kind = data::DatasetKind::SE2;
            g.size = 16;
            g.numEnvironments = 6;
            g.tasksPerEnvironment = 3;
            g.threads = 1;
            g.seed = 8;
            const auto p = (se2Dir() / "se2_16.avds").string();
            data::saveDataset(data::generateDataset(g), p);
            return p;
        }();
        return path;
    }
    /// A fresh (non-resuming) one-thread AVIN-SE2 run on the tiny SE(2) set, validated on it,
    /// writing @p modelName in the test directory.
    TrainOptions tinySe2Run(const std::string &modelName, int epochs, int batchSize)
    {
        TrainOptions o;
        o.trainSet = se2Data();
        o.validationSet = se2Data();
        o.output = (se2Dir() / modelName).string();
        o.resume = false;
        o.network = NetworkConfig::defaults(NetworkConfig::Arch::AVINSE2, 16);
        o.epochs = epochs;
        o.batchSize = batchSize;
        o.threads = 1;
        o.progress = false;
        return o;
    }
}  // namespace

TEST(TrainingSE2, TinyRunTrainsValidatesAndEvaluatesWithTurns)
{
    TrainOptions o = tinySe2Run("avinse2_tiny.pt", 2, 8);
    o.validateEvery = 1;
    std::filesystem::remove(o.output + ".ckpt");
    const auto summary = train(o);
    EXPECT_EQ(summary.epochsDone, 2);
    EXPECT_GE(summary.bestSuccess, 0.0);
    const Model m = Model::load(o.output, &o.network);
    ASSERT_TRUE(m.config().isSE2());
    EvalOptions eo;
    eo.threads = 1;
    eo.timedTasks = 2;
    const auto metrics = evaluate(m, data::loadDataset(se2Data()), eo);
    EXPECT_EQ(metrics.tasks, 18u);
    EXPECT_GE(metrics.accuracy, 0.0);
    EXPECT_LE(metrics.accuracy, 1.0);
    EXPECT_GE(metrics.success, 0.0);
    EXPECT_LE(metrics.success, 1.0);
    std::size_t outcomes = 0;
    for (const std::size_t n : metrics.outcomes)
        outcomes += n;
    EXPECT_EQ(outcomes, metrics.tasks);
}

TEST(TrainingSE2, DatasetsThatDoNotFitTheNetworkAreRefused)
{
    data::GenerateOptions g;
    g.size = 16;
    g.numEnvironments = 2;
    g.threads = 1;
    const auto twoD = data::generateDataset(g);
    const auto se2 = data::loadDataset(se2Data());
    const auto avin2d = NetworkConfig::defaults(NetworkConfig::Arch::AVIN2D, 16);
    const auto avinse2 = NetworkConfig::defaults(NetworkConfig::Arch::AVINSE2, 16);
    EXPECT_NO_THROW(checkDatasetFitsNetwork(twoD, avin2d, "2d"));
    EXPECT_NO_THROW(checkDatasetFitsNetwork(se2, avinse2, "se2"));
    auto message = [](const auto &f) {
        try
        {
            f();
        }
        catch (const InputError &e)
        {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    EXPECT_NE(message([&] { checkDatasetFitsNetwork(se2, avin2d, "se2.avds"); }).find("AVINSE2"), std::string::npos);
    EXPECT_NE(message([&] { checkDatasetFitsNetwork(twoD, avinse2, "2d.avds"); }).find("SE(2) dataset"), std::string::npos);
    auto otherCells = avinse2;
    otherCells.resolution = 0.1;
    EXPECT_NE(message([&] { checkDatasetFitsNetwork(se2, otherCells, "se2.avds"); }).find("resolution"), std::string::npos);
    EXPECT_THROW(evaluate(Model::create(avin2d, 1), se2, EvalOptions{}), InputError);
}

TEST(TrainingSE2, InitialWeightsStartTheRunAndForeignOnesAreRefused)
{
    // A model without footprint context fine-tuned with it: the parameters are the same tensors.
    auto before = NetworkConfig::defaults(NetworkConfig::Arch::AVINSE2, 16);
    before.footprintContext = false;
    const auto source = (se2Dir() / "init_source.pt").string();
    Model::create(before, 5).save(source);

    TrainOptions o = tinySe2Run("avinse2_init.pt", 1, 8);
    o.learningRate = 1e-12;  // one epoch that moves nothing measurably
    o.initWeights = source;
    train(o);
    const Model trained = Model::load(o.output, &o.network);
    const Model original = Model::load(source);
    const Model fresh = Model::create(o.network, o.seed);
    auto a = trained.impl()->net->named_parameters(), b = original.impl()->net->named_parameters(),
         c = fresh.impl()->net->named_parameters();
    bool differsFromFresh = false;
    for (const auto &p : b)
    {
        EXPECT_TRUE(torch::allclose(a[p.key()], p.value(), 1e-5, 1e-6)) << p.key();
        differsFromFresh = differsFromFresh || !torch::allclose(c[p.key()], p.value());
    }
    EXPECT_TRUE(differsFromFresh) << "the check cannot tell an initialised run from a fresh one";
    std::ifstream cardFile(o.output + ".json");
    const auto card = nlohmann::json::parse(cardFile);
    EXPECT_EQ(card.at("training").at("initial_weights"), source);
    EXPECT_EQ(card.at("architecture").at("footprint_context"), "true");

    auto refused = [&](const std::string &file, const std::string &needle) {
        TrainOptions bad = o;
        bad.initWeights = file;
        try
        {
            train(bad);
            ADD_FAILURE() << "accepted " << file;
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    const auto twoD = (se2Dir() / "init_2d.pt").string();
    Model::create(NetworkConfig::defaults(NetworkConfig::Arch::AVIN2D, 16), 1).save(twoD);
    refused(twoD, "architecture");
    auto wider = NetworkConfig::defaults(NetworkConfig::Arch::AVINSE2, 16);
    wider.levelFeatures = {1, 3, 10};
    const auto other = (se2Dir() / "init_other.pt").string();
    Model::create(wider, 1).save(other);
    refused(other, "q_reward2");
    refused((se2Dir() / "no_such_model.pt").string(), "no_such_model");
}

TEST(TrainingSE2, WeightAverageIsTheMovingAverageOfTheStepsAndOnlyTheModelFileUsesIt)
{
    TrainOptions o = tinySe2Run("avinse2_average.pt", 1, 32);  // the 18 tasks in one step: avg = d w0 + (1 - d) w1
    o.seed = 3;
    o.weightAverageDecay = 0.75;
    train(o);
    const Model saved = Model::load(o.output);
    const Model raw = Model::load(o.output + ".ckpt");  // the checkpoint holds the raw weights
    const Model initial = Model::create(o.network, o.seed);
    auto a = saved.impl()->net->named_parameters(), w1 = raw.impl()->net->named_parameters(),
         w0 = initial.impl()->net->named_parameters();
    bool moved = false;
    for (const auto &p : w0)
    {
        EXPECT_TRUE(torch::allclose(a[p.key()], 0.75 * p.value() + 0.25 * w1[p.key()], 1e-5, 1e-6)) << p.key();
        moved = moved || !torch::allclose(w1[p.key()], p.value());
    }
    EXPECT_TRUE(moved) << "the step changed nothing: the check would pass for any average";

    // Resumed for a second epoch (one more step): the checkpoint's average goes on from the first.
    TrainOptions more = o;
    more.resume = true;
    more.epochs = 2;
    train(more);
    const Model raw2 = Model::load(o.output + ".ckpt");
    torch::serialize::InputArchive ckpt, average;
    ckpt.load_from(o.output + ".ckpt");
    ckpt.read("weight_average", average);
    const auto first = saved.impl()->net->parameters(), second = raw2.impl()->net->parameters();
    for (std::size_t i = 0; i < first.size(); ++i)
    {
        torch::Tensor a2;
        average.read(std::to_string(i), a2);
        EXPECT_TRUE(torch::allclose(a2, 0.75 * first[i] + 0.25 * second[i], 1e-5, 1e-6)) << "parameter " << i;
    }
    std::ifstream cardFile(o.output + ".json");
    EXPECT_EQ(nlohmann::json::parse(cardFile).at("training").at("weight_average_decay"), 0.75);

    for (double bad : {1.0, -0.1, std::nan("")})
    {
        TrainOptions b = o;
        b.weightAverageDecay = bad;
        try
        {
            train(b);
            ADD_FAILURE() << "accepted decay " << bad;
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find("--weight-average"), std::string::npos) << e.what();
        }
    }
    // A run without averaging cannot resume one with it (and the other way round).
    TrainOptions plain = o;
    plain.resume = true;
    plain.epochs = 2;
    plain.weightAverageDecay = 0;
    EXPECT_THROW(train(plain), InputError);
}
