// Training, resume, schedules, model files and evaluation of the learning layer.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <optional>
#include <sstream>
#include <tuple>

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
    std::filesystem::path tempDir()
    {
        const auto d = std::filesystem::temp_directory_path() / "avin_training_test";
        std::filesystem::create_directories(d);
        return d;
    }

    /** A tiny 16x16 dataset pair, generated once. */
    const std::pair<std::string, std::string> &tinyData()
    {
        static const auto paths = [] {
            data::GenerateOptions g;
            g.size = 16;
            g.numEnvironments = 24;
            g.threads = 1;
            g.seed = 5;
            const auto dir = tempDir();
            const auto train = (dir / "train.avds").string(), val = (dir / "val.avds").string();
            data::saveDataset(data::generateDataset(g), train);
            g.numEnvironments = 6;
            g.seed = 6;
            data::saveDataset(data::generateDataset(g), val);
            return std::make_pair(train, val);
        }();
        return paths;
    }

    TrainOptions tinyOptions(const std::string &out)
    {
        TrainOptions o;
        o.trainSet = tinyData().first;
        o.validationSet = tinyData().second;
        o.output = out;
        o.network = NetworkConfig::defaults(NetworkConfig::Arch::AVIN2D, 16);
        o.network.features = 16;  // small and fast; the architecture is otherwise the paper's
        o.batchSize = 32;
        o.threads = 1;
        o.progress = false;
        o.validateEvery = 2;
        o.schedule = "cyclic";
        o.cycleEpochs = 2;
        return o;
    }

    std::vector<torch::Tensor> weights(const std::string &path)
    {
        const Model m = Model::load(path);
        std::vector<torch::Tensor> w;
        for (const auto &p : m.impl()->net->parameters())
            w.push_back(p.detach().clone());
        return w;
    }
    std::vector<torch::Tensor> checkpointWeights(const std::string &ckpt)
    {
        torch::serialize::InputArchive a;
        a.load_from(ckpt);
        const auto impl = readNetwork(a, ckpt, nullptr);
        std::vector<torch::Tensor> w;
        for (const auto &p : impl->net->parameters())
            w.push_back(p.detach().clone());
        return w;
    }
}  // namespace

TEST(Training, KilledAndResumedRunEndsWithTheSameWeights)
{
    const auto dir = tempDir();
    auto straight = tinyOptions((dir / "straight.pt").string());
    straight.resume = false;
    straight.epochs = 4;
    train(straight);

    auto resumed = tinyOptions((dir / "resumed.pt").string());
    resumed.resume = false;
    resumed.epochs = 2;  // "killed" after two epochs (the final checkpoint is written at exit)
    train(resumed);
    resumed.resume = true;
    resumed.epochs = 4;
    const auto s = train(resumed);
    EXPECT_EQ(s.epochsDone, 4);

    const auto a = checkpointWeights((dir / "straight.pt.ckpt").string());
    const auto b = checkpointWeights((dir / "resumed.pt.ckpt").string());
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_TRUE(torch::equal(a[i], b[i])) << "parameter " << i;
    // The best validated models agree as well.
    const auto ma = weights(straight.output), mb = weights(resumed.output);
    for (std::size_t i = 0; i < ma.size(); ++i)
        EXPECT_TRUE(torch::equal(ma[i], mb[i])) << "parameter " << i;
    // And the card says what was trained.
    std::ifstream card(straight.output + ".json");
    std::string text((std::istreambuf_iterator<char>(card)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("\"schedule\": \"cyclic\""), std::string::npos);
    EXPECT_NE(text.find("AVIN2D"), std::string::npos);
    EXPECT_NE(text.find("\"history_file\": \"straight.pt.history.csv\""), std::string::npos);

    // The training history survives the resume: one row per epoch, the same losses and validation
    // figures as the uninterrupted run (times differ).
    auto rows = [](const std::string &file) {
        std::ifstream in(file);
        std::vector<std::vector<std::string>> out;
        std::string line;
        while (std::getline(in, line))
        {
            std::vector<std::string> fields;
            std::stringstream ss(line);
            std::string f;
            while (std::getline(ss, f, ','))
                fields.push_back(f);
            if (!line.empty() && line.back() == ',')
                fields.emplace_back();
            out.push_back(fields);
        }
        return out;
    };
    const auto ha = rows(straight.output + ".history.csv"), hb = rows(resumed.output + ".history.csv");
    ASSERT_EQ(ha.size(), 5u) << "header + 4 epochs";
    ASSERT_EQ(hb.size(), ha.size());
    EXPECT_EQ(ha[0][0], "epoch");
    for (std::size_t r = 1; r < ha.size(); ++r)
    {
        ASSERT_EQ(ha[r].size(), 9u) << "row " << r;
        ASSERT_EQ(hb[r].size(), 9u) << "row " << r;
        EXPECT_EQ(ha[r][0], std::to_string(r));
        for (const std::size_t c : {0u, 3u, 4u, 5u, 6u, 7u, 8u})  // all but the CPU and wall times
            EXPECT_EQ(ha[r][c], hb[r][c]) << "row " << r << " column " << ha[0][c];
    }
}

TEST(Training, BudgetSpentBeforeAnyValidationStillValidatesAndRecordsTheModel)
{
    const auto dir = tempDir();
    auto o = tinyOptions((dir / "budget.pt").string());
    o.resume = false;
    o.epochs = 3;
    o.validateEvery = 100;     // no scheduled validation before the budget ends
    o.cpuBudgetSeconds = 1e-6;  // spent before the first epoch
    const auto s = train(o);
    EXPECT_TRUE(s.stoppedByBudget);
    EXPECT_EQ(s.epochsDone, 0);
    EXPECT_EQ(s.bestEpoch, 0) << "the untrained model is validated and kept";
    EXPECT_NO_THROW(Model::load(o.output));
    std::ifstream history(o.output + ".history.csv");
    std::string header, row;
    ASSERT_TRUE(std::getline(history, header));
    EXPECT_EQ(header.rfind("epoch,cpu_seconds,", 0), 0u) << header;
    EXPECT_FALSE(std::getline(history, row)) << "no epoch ran: " << row;

    // The checkpoint knows that validation: a resume with budget left trains on and keeps the
    // figures of every epoch.
    o.resume = true;
    o.cpuBudgetSeconds = 0;
    o.validateEvery = 1;
    const auto r = train(o);
    EXPECT_EQ(r.epochsDone, 3);
    std::ifstream again(o.output + ".history.csv");
    int rows = -1;
    for (std::string line; std::getline(again, line);)
        ++rows;
    EXPECT_EQ(rows, 3);
}

TEST(Training, WorldsWithDifferentMoveRulesAreNotMixedAndTheCardSaysWhichOne)
{
    const auto dir = tempDir();
    data::GenerateOptions g;
    g.size = 16;
    g.numEnvironments = 6;
    g.threads = 1;
    g.seed = 9;
    g.cornerCutting = true;
    const auto cuttingVal = (dir / "val_cc.avds").string();
    data::saveDataset(data::generateDataset(g), cuttingVal);
    auto o = tinyOptions((dir / "mixed.pt").string());
    o.resume = false;
    o.epochs = 1;
    o.validationSet = cuttingVal;  // training set: no corner cutting
    try
    {
        train(o);
        ADD_FAILURE() << "a corner-cutting validation set was accepted for a training set without";
    }
    catch (const InputError &e)
    {
        EXPECT_NE(std::string(e.what()).find("corner cutting"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(cuttingVal), std::string::npos) << e.what();
    }
    // Same rule on both sides: trains, and the card records the rule.
    g.numEnvironments = 12;
    g.seed = 10;
    const auto cuttingTrain = (dir / "train_cc.avds").string();
    data::saveDataset(data::generateDataset(g), cuttingTrain);
    o.trainSet = cuttingTrain;
    train(o);
    std::ifstream in(o.output + ".json");
    const auto card = nlohmann::json::parse(in);
    EXPECT_EQ(card.at("dataset").at("corner_cutting"), true);
    EXPECT_EQ(cardCornerCutting(o.output), std::optional<bool>(true));

    // The card reader the OMPL planners use: no card or no entry = unknown; a broken card is an
    // error naming it.
    EXPECT_EQ(cardCornerCutting((dir / "no_such_model.pt").string()), std::nullopt);
    const auto cardOf = [&](const std::string &name, const std::string &text) {
        const auto model = (dir / name).string();
        std::ofstream(model + ".json") << text;
        return model;
    };
    EXPECT_EQ(cardCornerCutting(cardOf("old.pt", R"({"dataset": {"kind": "grid2d"}})")), std::nullopt);
    EXPECT_EQ(cardCornerCutting(cardOf("plain.pt", R"({"dataset": {"corner_cutting": false}})")), std::optional<bool>(false));
    for (const auto &[name, text, hint] : {std::tuple<std::string, std::string, std::string>{"trunc.pt", R"({"dataset": {"corn)", "not a JSON object"},
                                           {"array.pt", "[1, 2]", "not a JSON object"},
                                           {"empty.pt", "", "not a JSON object"},
                                           {"number.pt", R"({"dataset": {"corner_cutting": 1}})", "expected true or false, found 1"}})
    {
        const auto model = cardOf(name, text);
        try
        {
            cardCornerCutting(model);
            ADD_FAILURE() << name << " accepted";
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(model + ".json"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(hint), std::string::npos) << e.what();
        }
    }
}

TEST(Training, BadOptionsAreRefusedNamingTheOption)
{
    const auto dir = tempDir();
    const std::vector<std::pair<std::string, std::function<void(TrainOptions &)>>> cases = {
        {"--epochs", [](TrainOptions &o) { o.epochs = 0; }},
        {"--cpu-budget-min", [](TrainOptions &o) { o.cpuBudgetSeconds = -180; }},
        {"--cpu-budget-min", [](TrainOptions &o) { o.cpuBudgetSeconds = std::nan(""); }},
        {"--validate-every", [](TrainOptions &o) { o.validateEvery = 0; }},
        {"--val-envs", [](TrainOptions &o) { o.validationEnvironments = -1; }},
        {"--checkpoint-min", [](TrainOptions &o) { o.checkpointMinutes = -1; }},
        {"--threads", [](TrainOptions &o) { o.threads = 0; }},
        {"--batch", [](TrainOptions &o) { o.batchSize = 0; }},
        {"--schedule", [](TrainOptions &o) { o.schedule = "sawtooth"; }},
    };
    for (const auto &[option, spoil] : cases)
    {
        auto o = tinyOptions((dir / "bad.pt").string());
        o.resume = false;
        spoil(o);
        try
        {
            train(o);
            ADD_FAILURE() << option << ": accepted";
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
        }
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "bad.pt")) << "a refused run wrote a model";
}

TEST(Training, ResumingWithOtherOptionsIsRefused)
{
    const auto dir = tempDir();
    auto o = tinyOptions((dir / "refuse.pt").string());
    o.resume = false;
    o.epochs = 1;
    train(o);
    o.resume = true;
    o.epochs = 2;
    o.learningRate = 5e-3;
    try
    {
        train(o);
        ADD_FAILURE() << "resumed with another learning rate";
    }
    catch (const InputError &e)
    {
        EXPECT_NE(std::string(e.what()).find("other options"), std::string::npos) << e.what();
    }
}

TEST(Training, ResumingOnOtherTrainingDataIsRefused)
{
    // Same options, other data (here the validation split as training set): the fingerprint of the
    // options alone would let the run continue silently on the wrong data.
    const auto dir = tempDir();
    auto o = tinyOptions((dir / "data.pt").string());
    o.resume = false;
    o.epochs = 1;
    train(o);
    o.resume = true;
    o.epochs = 2;
    o.trainSet = tinyData().second;
    try
    {
        train(o);
        ADD_FAILURE() << "resumed on another training set";
    }
    catch (const InputError &e)
    {
        EXPECT_NE(std::string(e.what()).find("other training data"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("checksum="), std::string::npos) << e.what();
    }
    o.trainSet = tinyData().first;  // the same data resumes
    EXPECT_NO_THROW(train(o));
}

TEST(Training, CyclicScheduleFollowsThePaper)
{
    TrainOptions o;
    o.schedule = "cyclic";
    o.learningRate = 1e-3;
    bool restart = false;
    EXPECT_DOUBLE_EQ(scheduledLearningRate(o, 0, &restart), 1e-3);
    EXPECT_FALSE(restart);
    EXPECT_NEAR(scheduledLearningRate(o, 24), 1e-4 + 0.5 * (1e-3 - 1e-4), 1e-12);  // half-way down the cosine
    EXPECT_LT(scheduledLearningRate(o, 47), 1.1e-4);
    EXPECT_NEAR(scheduledLearningRate(o, 48, &restart), 0.95e-3, 1e-12);  // 2nd cycle: 0.95 x lr
    EXPECT_TRUE(restart);
    EXPECT_NEAR(scheduledLearningRate(o, 48 + 72, &restart), 0.95 * 0.95e-3, 1e-12);  // 2nd cycle is 72 epochs
    EXPECT_TRUE(restart);
    o.schedule = "fixed";
    EXPECT_DOUBLE_EQ(scheduledLearningRate(o, 500), 1e-3);
}

TEST(ModelFiles, BadFilesGiveErrorsNamingTheProblem)
{
    const auto dir = tempDir();
    const auto good = (dir / "good.pt").string();
    const auto cfg = NetworkConfig::defaults(NetworkConfig::Arch::VIN, 16);
    Model::create(cfg, 1).save(good);
    EXPECT_NO_THROW(Model::load(good, &cfg));

    auto expectError = [](const std::string &path, const NetworkConfig *expected, const std::string &hint) {
        try
        {
            Model::load(path, expected);
            ADD_FAILURE() << path << " accepted";
        }
        catch (const InputError &e)
        {
            const std::string m = e.what();
            EXPECT_NE(m.find(path), std::string::npos) << m;
            EXPECT_NE(m.find(hint), std::string::npos) << m;
        }
    };
    expectError((dir / "missing.pt").string(), nullptr, "cannot open");
    const auto garbage = (dir / "garbage.pt").string();
    std::ofstream(garbage) << "this is not a model";
    expectError(garbage, nullptr, "to be a model file");
    std::ifstream in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto truncated = (dir / "truncated.pt").string();
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    expectError(truncated, nullptr, "model file");
    // One flipped byte anywhere is caught by the archive check before LibTorch parses the file
    // (LibTorch itself segfaulted on some of these), unless it lies in the zip's alignment padding:
    // then the file loads with exactly the original weights. Never a silently different model.
    const auto flipped = (dir / "flipped.pt").string();
    const auto original = weights(good);
    int refused = 0;
    for (std::size_t k = 1; k < 64; ++k)
    {
        std::string spoilt = bytes;
        spoilt[spoilt.size() * k / 64] ^= 0x5a;
        std::ofstream(flipped, std::ios::binary | std::ios::trunc) << spoilt;
        try
        {
            const auto loaded = weights(flipped);
            ASSERT_EQ(loaded.size(), original.size());
            for (std::size_t i = 0; i < loaded.size(); ++i)
                EXPECT_TRUE(torch::equal(loaded[i], original[i])) << "byte " << spoilt.size() * k / 64;
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(flipped), std::string::npos) << e.what();
            ++refused;
        }
    }
    EXPECT_GT(refused, 48) << "most bytes of a model file are checked content";
    // Another architecture or size than the caller expects: both are named.
    const auto avin = NetworkConfig::defaults(NetworkConfig::Arch::AVIN2D, 32);
    expectError(good, &avin, "expected");
    expectError(good, &avin, "arch=VIN");
    expectError(good, &avin, "arch=AVIN2D");
    // A foreign LibTorch archive (valid zip, no AVIN tag).
    torch::serialize::OutputArchive foreign;
    foreign.write("x", torch::ones({2}));
    const auto foreignPath = (dir / "foreign.pt").string();
    foreign.save_to(foreignPath);
    expectError(foreignPath, nullptr, "not an AVIN model");
}

TEST(Evaluation, BadOptionsAreRefusedNamingTheOption)
{
    const auto ds = data::loadDataset(tinyData().second);
    const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::HVIN, 16), 3);
    const std::vector<std::pair<std::string, std::function<void(EvalOptions &)>>> cases = {
        {"--threads", [](EvalOptions &o) { o.threads = 0; }},
        {"--timed", [](EvalOptions &o) { o.timedTasks = -1; }},
        {"--max-envs", [](EvalOptions &o) { o.maxEnvironments = -2; }},
        {"maxBatch", [](EvalOptions &o) { o.maxBatch = 0; }},
    };
    for (const auto &[option, spoil] : cases)
    {
        EvalOptions eo;
        spoil(eo);
        try
        {
            evaluate(m, ds, eo);
            ADD_FAILURE() << option << ": accepted";
        }
        catch (const InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
        }
    }
}

TEST(Evaluation, MetricsAreConsistentAndRolloutsFollowTheRules)
{
    const auto ds = data::loadDataset(tinyData().second);
    const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::HVIN, 16), 3);
    EvalOptions eo;
    eo.timedTasks = 5;
    const auto r = evaluate(m, ds, eo);
    EXPECT_EQ(r.tasks, ds.numTasks());
    std::size_t total = 0;
    for (auto c : r.outcomes)
        total += c;
    EXPECT_EQ(total, r.tasks);
    EXPECT_NEAR(r.success, static_cast<double>(r.outcomes[0]) / r.tasks, 1e-12);
    EXPECT_GE(r.accuracy, 0.0);
    EXPECT_LE(r.accuracy, 1.0);
    EXPECT_EQ(r.timedTasks, 5u);
    EXPECT_GT(r.meanPlanningMs, 0.0);
    EXPECT_GT(r.peakRssMiB, 10.0);
    if (r.outcomes[0] > 0)
    {
        EXPECT_GE(r.pathDifference, -1e-9);  // never shorter than the optimum
    }
    // The per-task records add up to the summary metrics, in dataset order.
    ASSERT_EQ(r.perTask.size(), r.tasks);
    std::size_t correct = 0, outcomeCounts[4] = {0, 0, 0, 0}, i = 0, poseCollisions = 0;
    for (std::size_t e = 0; e < ds.environments.size(); ++e)
        for (std::size_t t = 0; t < ds.environments[e].tasks.size(); ++t, ++i)
        {
            const auto &rec = r.perTask[i];
            EXPECT_EQ(rec.environment, e);
            EXPECT_EQ(rec.task, t);
            EXPECT_EQ(rec.goal, ds.environments[e].tasks[t].goal);
            EXPECT_EQ(rec.optimalCost, ds.environments[e].tasks[t].cost);
            EXPECT_GE(rec.networkFirstAction, 0);
            correct += rec.networkFirstAction == rec.expertFirstAction;
            ++outcomeCounts[static_cast<int>(rec.outcome)];
            if (rec.outcome == data::RolloutOutcome::Success)
                EXPECT_LE(rec.steps, 2 * rec.expertActions);
            EXPECT_EQ(rec.outcome == data::RolloutOutcome::Collision, rec.collision != EvalTaskRecord::Collision::None);
            poseCollisions += rec.collision == EvalTaskRecord::Collision::Pose;
        }
    EXPECT_NEAR(r.accuracy, static_cast<double>(correct) / r.tasks, 1e-12);
    for (int k = 0; k < 4; ++k)
        EXPECT_EQ(outcomeCounts[k], r.outcomes[k]);
    EXPECT_EQ(r.poseCollisions, poseCollisions);
    EXPECT_EQ(r.poseCollisions + r.motionCollisions, r.outcomes[1]);
}

// Valid-action masking: Model::act takes the best allowed action (a row that allows nothing keeps
// the unmasked argmax), and an evaluation with masking has no collisions where every reachable cell
// has a valid move (2D moves are reversible), while the same untrained network collides without it.
TEST(Evaluation, ValidActionMaskingChoosesTheBestAllowedActionAndRemovesCollisions)
{
    const auto ds = data::loadDataset(tinyData().second);
    const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::HVIN, 16), 3);
    const auto tasks = rolloutTasks(ds);
    const int B = 12, A = 8;
    data::WindowBatch w;
    w.resize(16, B);
    for (int b = 0; b < B; ++b)
        data::fillWindow(*tasks[static_cast<std::size_t>(b)].map, tasks[static_cast<std::size_t>(b)].start,
                         tasks[static_cast<std::size_t>(b)].goal, false, w, b);
    std::vector<float> logits;
    m.logits(w, logits);
    std::vector<int> plain, masked;
    m.act(w, plain);
    // Forbid each row's argmax; row 0 forbids everything.
    w.allowed.assign(static_cast<std::size_t>(B * A), 1);
    for (int b = 0; b < B; ++b)
        w.allowed[static_cast<std::size_t>(b * A + plain[static_cast<std::size_t>(b)])] = 0;
    std::fill(w.allowed.begin(), w.allowed.begin() + A, 0);
    m.act(w, masked);
    EXPECT_EQ(masked[0], plain[0]);
    for (int b = 1; b < B; ++b)
    {
        int second = -1;
        for (int a = 0; a < A; ++a)
            if (a != plain[static_cast<std::size_t>(b)] &&
                (second < 0 || logits[static_cast<std::size_t>(b * A + a)] > logits[static_cast<std::size_t>(b * A + second)]))
                second = a;
        EXPECT_EQ(masked[static_cast<std::size_t>(b)], second) << "window " << b;
    }
    w.allowed.resize(5);
    EXPECT_THROW(m.act(w, masked), avin::Error);

    EvalOptions eo;
    eo.timedTasks = 3;
    const auto pure = evaluate(m, ds, eo);
    eo.validActionsOnly = true;
    const auto withMask = evaluate(m, ds, eo);
    EXPECT_GT(pure.outcomes[1], 0u);
    EXPECT_EQ(withMask.outcomes[1], 0u);
    EXPECT_EQ(withMask.tasks, pure.tasks);
    for (std::size_t i = 0; i < withMask.perTask.size(); ++i)
        if (withMask.perTask[i].outcome == data::RolloutOutcome::Success)
            EXPECT_LE(withMask.perTask[i].steps, 2 * withMask.perTask[i].expertActions);
}

// The invalid-action loss in 2D follows the dataset's move rule: at (almost) frozen weights and one
// batch it adds lambda (-log P(valid moves)) to the epoch loss, linearly in lambda.
TEST(Training, InvalidActionLossIn2DIsLinearInItsWeight)
{
    const auto dir = tempDir();
    double loss[3];
    for (const int lambda : {0, 1, 3})
    {
        auto o = tinyOptions((dir / ("invalid2d_" + std::to_string(lambda) + ".pt")).string());
        o.resume = false;
        o.epochs = 1;
        o.batchSize = 512;  // every training task in one batch
        o.learningRate = 1e-12;
        o.invalidActionLossWeight = lambda;
        train(o);
        std::ifstream history(o.output + ".history.csv");
        std::string line, field;
        std::getline(history, line);
        std::getline(history, line);
        std::stringstream row(line);
        for (int c = 0; c < 5; ++c)
            std::getline(row, field, ',');
        loss[lambda == 3 ? 2 : lambda] = std::stod(field);
    }
    const double term = loss[1] - loss[0];
    EXPECT_GT(term, 1e-3);
    EXPECT_NEAR(loss[2] - loss[0], 3 * term, 1e-4 + 1e-3 * term);
}

TEST(ModelFiles, CardsNestedTooDeepAreRefusedBeforeTheyAreRewritten)
{
    // json::dump recurses once per level: a card nested 100,000 deep would overflow the stack when
    // `avin eval --record` or a resumed training rewrites it.
    const auto dir = tempDir();
    const auto model = (dir / "deep.pt").string();
    std::ofstream(model + ".json") << "{\"dataset\": {\"corner_cutting\": " << std::string(100000, '[')
                                   << std::string(100000, ']') << "}}";
    try
    {
        cardCornerCutting(model);
        ADD_FAILURE() << "accepted";
    }
    catch (const InputError &e)
    {
        EXPECT_NE(std::string(e.what()).find("nested more than 64"), std::string::npos) << e.what();
    }
    // Brackets inside strings do not count.
    std::ofstream(model + ".json", std::ios::trunc) << "{\"note\": \"" << std::string(200, '[') << "\\\"\", \"dataset\": {\"corner_cutting\": true}}";
    EXPECT_EQ(cardCornerCutting(model), std::optional<bool>(true));
}

TEST(Evaluation, MovingAITasksFollowTheMoveRuleAndSayWhatWasDropped)
{
    // Row 0 (MovingAI counts rows from the top): ".@..", row 1: "@...". From (0,0) to (1,1) only a
    // diagonal between two blocked cells leads: a path with corner cutting, none without.
    const auto dir = tempDir();
    std::ofstream(dir / "m.map") << "type octile\nheight 2\nwidth 4\nmap\n.@..\n@...\n";
    std::ofstream(dir / "m.scen") << "version 1\n"
                                  << "0\tm.map\t4\t2\t0\t0\t1\t1\t1.41421356\n"  // corner cut only
                                  << "0\tm.map\t4\t2\t2\t0\t3\t1\t1.41421356\n"  // a free diagonal
                                  << "0\tm.map\t4\t2\t3\t0\t3\t0\t0\n"           // start = goal
                                  << "0\tm.map\t4\t2\t2\t0\t1\t1\t5\n";          // a wrong optimal length
    const std::string map = (dir / "m.map").string(), scen = (dir / "m.scen").string();
    MovingAIReport plain, cut;
    const auto a = datasetFromMovingAI(map, scen, 0, false, &plain);
    EXPECT_FALSE(a.cornerCutting);
    EXPECT_EQ(plain.tasks, 2u);
    EXPECT_EQ(plain.unreachable, 1u);
    EXPECT_EQ(plain.trivial, 1u);
    EXPECT_EQ(plain.lengthMismatch, 1u);
    ASSERT_EQ(a.environments.size(), 2u);
    EXPECT_DOUBLE_EQ(a.environments[0].tasks[0].cost, 1.41421356);  // the scenario's length, as agreed
    EXPECT_NEAR(a.environments[1].tasks[0].cost, 2.0, 1e-12);        // the expert's (no diagonal past a corner), not 5
    const auto b = datasetFromMovingAI(map, scen, 0, true, &cut);
    EXPECT_TRUE(b.cornerCutting);
    EXPECT_EQ(cut.tasks, 3u);
    EXPECT_EQ(cut.unreachable, 0u);
    ASSERT_EQ(b.environments.size(), 3u);
    EXPECT_EQ(b.environments[0].tasks[0].path.size(), 2u);  // the corner-cutting diagonal
    // The expert path is the dataset generator's: the Dijkstra tree from the start.
    for (const auto &env : b.environments)
        EXPECT_EQ(env.tasks[0].path.front(), env.start);
}
