// Special files and hostile text for the readers outside map_io (which has its own tests): every
// reader refuses a directory, a FIFO, a device and a symlink loop with an InputError naming the file,
// without blocking; footprint YAML of the wrong shape is an InputError, not a YAML exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include <unistd.h>

#include "../support/temp_dir.h"
#include "avin/grid/atomic_file.h"
#include "avin/data/dataset.h"
#include "avin/grid/error.h"
#include "avin/grid/footprint.h"
#include "avin/grid/input_file.h"
#include "avin/grid/map_io.h"

using avin::InputError;
using avin::test::TempDir;

namespace
{
    template <typename F>
    void expectInputError(F &&f, const std::string &source, const std::string &hint)
    {
        try
        {
            f();
            ADD_FAILURE() << "no error for " << source;
        }
        catch (const InputError &e)
        {
            const std::string m = e.what();
            EXPECT_NE(m.find(source), std::string::npos) << m;
            EXPECT_NE(m.find(hint), std::string::npos) << m;
        }
    }

    /** Each reader of a user file, by name. */
    const std::vector<std::pair<std::string, std::function<void(const std::string &)>>> &readers()
    {
        static const std::vector<std::pair<std::string, std::function<void(const std::string &)>>> r = {
            {"footprint", [](const std::string &p) { avin::grid::Footprint::loadYaml(p); }},
            {"dataset", [](const std::string &p) { avin::data::loadDataset(p); }},
            {"map yaml", [](const std::string &p) { avin::grid::loadMapServer(p); }},
            {"image", [](const std::string &p) { avin::grid::loadImageMap(p, 1, 0, 0); }},
            {"movingai map", [](const std::string &p) { avin::grid::loadMovingAIMap(p); }},
            {"movingai scen", [](const std::string &p) { avin::grid::loadMovingAIScen(p); }},
            {"raw read", [](const std::string &p) { avin::readInputFile(p, "file", 1 << 20); }},
        };
        return r;
    }
}  // namespace

TEST(InputFile, EveryReaderRefusesSpecialFilesWithoutBlocking)
{
    TempDir dir("avin_input_file");
    const std::vector<std::pair<std::string, std::string>> special = {
        {dir.subdir("a_directory"), "not a regular file"},
        {dir.fifo("a_fifo"), "not a regular file"},
        {"/dev/zero", "not a regular file"},
        {dir.symlinkLoop("a_loop"), "symbolic links"},
        {dir.file("absent"), "not found"},
    };
    for (const auto &[name, read] : readers())
        for (const auto &[path, hint] : special)
        {
            SCOPED_TRACE(name + " <- " + path);
            expectInputError([&] { read(path); }, path, hint);
        }
}

TEST(InputFile, SizeLimitIsTheFormatsOwn)
{
    TempDir dir("avin_input_file");
    const std::string p = dir.write("big", std::string(2000, 'x'));
    EXPECT_EQ(avin::readInputFile(p, "thing", 2000).size(), 2000u);
    expectInputError([&] { avin::readInputFile(p, "thing", 1999); }, p, "more than the limit of 1999 bytes for a thing");
    EXPECT_EQ(avin::requireRegularFile(p, "thing", 2000), 2000u);
}

TEST(InputFile, FootprintYamlOfTheWrongShape)
{
    TempDir dir("avin_input_file");
    const std::string wheel = "  - {x: 0.4, y: 0.4, length: 0.1, width: 0.1}\n";
    auto check = [&](const std::string &text, const std::string &hint) {
        const std::string p = dir.write("f.yaml", text);
        SCOPED_TRACE(text);
        expectInputError([&] { avin::grid::Footprint::loadYaml(p); }, p, hint);
    };
    // Keys and names that are lists or mappings once escaped as YAML::TypedBadConversion (exit 3).
    check("[a, b]: 1\nwheels:\n" + wheel, "expected a plain name");
    check("name: [a, b]\nwheels:\n" + wheel, "name: expected a plain name");
    check("name: {a: 1}\nwheels:\n" + wheel, "name: expected a plain name");
    check("wheels:\n  - {[x]: 0.4, y: 0.4, length: 0.1, width: 0.1}\n", "wheels[0] key");
    check("wheels:\n  - {x: [1], y: 0.4, length: 0.1, width: 0.1}\n", "wheels[0].x");
    check("wheels: [\n", "YAML error");
    check("\x01\x02: 3\nwheels:\n" + wheel, "unknown key");
    EXPECT_EQ(avin::grid::Footprint::loadYaml(dir.write("ok.yaml", "name: r\nwheels:\n" + wheel)).wheels().size(), 1u);
}

TEST(InputFile, MessagesNeverQuoteAForeignFile)
{
    // A secret given as a map image, a MovingAI map or a scenario: the reader says what it expected,
    // and none of the file's bytes reach the message (it may be printed or logged).
    TempDir dir("avin_input_file");
    const std::string secret = "root:$6$SECRETHASH:19000:0:99999:7:::\n";
    const std::string p = dir.write("shadow", secret);
    const std::string yaml = dir.write("m.yaml", "image: shadow\nresolution: 1\norigin: [0, 0, 0]\n"
                                                 "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    for (const auto &read : {std::function<void()>([&] { avin::grid::loadMapServer(yaml); }),
                             std::function<void()>([&] { avin::grid::loadMapServer(p); }),
                             std::function<void()>([&] { avin::grid::loadMovingAIMap(p); }),
                             std::function<void()>([&] { avin::grid::loadMovingAIScen(p); }),
                             std::function<void()>([&] { avin::grid::Footprint::loadYaml(p); }),
                             std::function<void()>([&] { avin::data::loadDataset(p); })})
    {
        try
        {
            read();
            ADD_FAILURE() << "no error";
        }
        catch (const InputError &e)
        {
            EXPECT_EQ(std::string(e.what()).find("SECRET"), std::string::npos) << e.what();
            EXPECT_EQ(std::string(e.what()).find("root"), std::string::npos) << e.what();
        }
    }
}

TEST(AtomicFile, TemporariesOfKilledWritersAreRemovedOnTheNextWrite)
{
    TempDir dir("avin_input_file");
    // pid 2^22 + 1 is above Linux's pid_max limit, so no process has it; our own pid is alive.
    const std::string dead = dir.write(".out.bin.tmp.4194305.0", "half");
    const std::string live = dir.write(".out.bin.tmp." + std::to_string(::getpid()) + ".99", "busy");
    const std::string other = dir.write(".other.bin.tmp.4194305.0", "not ours");
    avin::writeFileAtomic(dir.file("out.bin"), "whole");
    EXPECT_FALSE(std::filesystem::exists(dead));
    EXPECT_TRUE(std::filesystem::exists(live)) << "a running writer's file must stay";
    EXPECT_TRUE(std::filesystem::exists(other)) << "only temporaries of the file written are touched";
    EXPECT_EQ(avin::readInputFile(dir.file("out.bin"), "file", 100), "whole");
}
