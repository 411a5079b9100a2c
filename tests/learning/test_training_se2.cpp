// AVIN-SE2 through the trainer and the evaluator: a tiny SE(2) run trains, validates, saves a model
// that loads and evaluates with turns (lattice motion checks); datasets that do not fit the network
// are refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/grid/footprint.h"
#include "avin/learning/evaluator.h"
#include "avin/learning/model.h"
#include "avin/learning/trainer.h"
#include "avin/search/se2_lattice.h"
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

namespace
{
    /** The loss column of epoch @p epoch in a run's history file. */
    double historyLoss(const std::string &model, int epoch)
    {
        std::ifstream in(model + ".history.csv");
        std::string line;
        for (int i = 0; i <= epoch && std::getline(in, line); ++i)
        {
        }
        std::stringstream row(line);
        std::string field;
        for (int c = 0; c < 5; ++c)
            std::getline(row, field, ',');  // epoch, cpu, wall, lr, loss
        return std::stod(field);
    }

    /** Mean probability the model gives the invalid actions at the start pose of every task. */
    double invalidMassAtStarts(const Model &m, const data::Dataset &ds)
    {
        const auto geometry = std::make_shared<const search::SE2LatticeGeometry>(grid::Footprint::centauro(),
                                                                                 ds.resolution, ds.numHeadings);
        double mass = 0;
        int n = 0;
        for (const auto &env : ds.environments)
        {
            const search::SE2LatticeEnvironment lattice(env.map, geometry);
            for (const auto &t : env.tasks)
            {
                data::WindowBatch w;
                w.resize(m.config().mapSize, 1);
                data::fillWindow(env.map, t.path.front(), t.goal, true, w, 0);
                std::vector<float> logits;
                m.logits(w, logits);
                const auto p = torch::softmax(torch::tensor(logits), 0);
                for (int a = 0; a < 10; ++a)
                    if (!lattice.motionValid(t.path.front().x, t.path.front().y, t.path.front().h, a))
                        mass += p[a].item<double>();
                ++n;
            }
        }
        return mass / n;
    }
}  // namespace

// The invalid-action loss is cross-entropy + lambda (-log P(valid)): at (almost) frozen weights
// and one batch, the epoch loss grows linearly in lambda from the plain cross-entropy; trained for
// a few epochs it leaves less probability on the actions that would collide than imitation alone.
TEST(TrainingSE2, InvalidActionLossIsMinusLogPValidAndLowersTheInvalidMass)
{
    double loss[3];
    for (const int lambda : {0, 1, 2})
    {
        TrainOptions o = tinySe2Run("avinse2_invalid_" + std::to_string(lambda) + ".pt", 1, 64);  // one batch
        o.learningRate = 1e-12;
        o.invalidActionLossWeight = lambda;
        train(o);
        loss[lambda] = historyLoss(o.output, 1);
        if (lambda == 1)
        {
            std::ifstream in(o.output + ".json");
            const auto card = nlohmann::json::parse(in);
            EXPECT_EQ(card["training"]["invalid_action_loss"], 1.0);
        }
    }
    const double term = loss[1] - loss[0];
    EXPECT_GT(term, 1e-3);  // an untrained network gives the colliding actions real probability
    EXPECT_NEAR(loss[2] - loss[0], 2 * term, 1e-4 + 1e-3 * term);

    const auto ds = data::loadDataset(se2Data());
    double mass[2];
    for (const int lambda : {0, 2})
    {
        TrainOptions o = tinySe2Run("avinse2_invalid_train_" + std::to_string(lambda) + ".pt", 15, 8);
        o.invalidActionLossWeight = lambda;
        o.validateEvery = 15;
        train(o);
        mass[lambda / 2] = invalidMassAtStarts(Model::load(o.output), ds);
    }
    std::cout << "[ invalid-action loss ] invalid mass at the starts: without " << mass[0] << ", with " << mass[1]
              << std::endl;
    EXPECT_LT(mass[1], 0.8 * mass[0]);

    for (const double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    {
        TrainOptions o = tinySe2Run("avinse2_invalid_bad.pt", 1, 8);
        o.invalidActionLossWeight = bad;
        try
        {
            train(o);
            ADD_FAILURE() << bad << " accepted";
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find("--invalid-action-loss"), std::string::npos) << e.what();
        }
    }
}
