// checkTorchArchive: every shipped model and checkpoint passes; damaged copies (built here, in a
// fresh temporary directory, from the smallest shipped model) are refused with an InputError that
// names the file and the entry. Torch-free: also builds alone under ASan/UBSan.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "avin/grid/error.h"
#include "avin/learning/archive_check.h"

using namespace avin::learning;
namespace fs = std::filesystem;

#define EXPECT_CONTAINS(text, part) EXPECT_NE((text).find(part), std::string::npos) << "message: " << (text)

namespace
{
    const std::string SOURCE_DIR = AVIN_SOURCE_DIR;
    const std::string SMALL_MODEL = SOURCE_DIR + "/models/hvin_grid2d_32.pt";
    const std::string SMALL_CHECKPOINT = SOURCE_DIR + "/models/hvin_grid2d_32.pt.ckpt";
    const std::string STORED_CODE = "archive/code/__torch__/___torch_mangle_1.py";    // method 0 in the file
    const std::string DEFLATED_CODE = "archive/code/__torch__/___torch_mangle_0.py";  // method 8 in the file

    std::string readAll(const std::string &path)
    {
        std::ifstream in(path, std::ios::binary);
        std::ostringstream s;
        s << in.rdbuf();
        if (!in)
            throw std::runtime_error("cannot read test input " + path);
        return s.str();
    }
    void writeAll(const fs::path &path, const std::string &bytes)
    {
        std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    }

    /** A fresh directory, removed with everything in it. */
    class TempDir
    {
    public:
        TempDir()
        {
            std::string t = (fs::temp_directory_path() / "avin_archive_check_XXXXXX").string();
            if (!::mkdtemp(t.data()))
                throw std::runtime_error("mkdtemp failed");
            path_ = t;
        }
        ~TempDir()
        {
            std::error_code ec;
            fs::remove_all(path_, ec);
        }
        fs::path operator/(const std::string &name) const
        {
            return path_ / name;
        }

    private:
        fs::path path_;
    };

    std::uint64_t rd(std::string_view b, std::size_t at, int n)
    {
        std::uint64_t v = 0;
        for (int i = n - 1; i >= 0; --i)
            v = (v << 8) | static_cast<unsigned char>(b.at(at + std::size_t(i)));
        return v;
    }
    void put(std::string &out, std::uint64_t v, int n)
    {
        for (int i = 0; i < n; ++i)
            out += char((v >> (8 * i)) & 0xff);
    }

    struct ZipEntry
    {
        std::string name;
        std::uint16_t method = 0, flags = 0x0800;
        std::uint32_t crc = 0;
        std::uint64_t size = 0;
        std::string raw;              // the data as stored (compressed for method 8)
        std::size_t local = 0, data = 0, central = 0;  // offsets in the file read
        int centralCopies = 1;        // > 1: the central directory lists the entry again
    };

    /** Entries of a shipped (trusted) archive, with where they lie. */
    std::vector<ZipEntry> readZip(const std::string &b)
    {
        const auto end = b.rfind(std::string("PK\x05\x06", 4));
        std::vector<ZipEntry> out;
        std::size_t pos = rd(b, end + 16, 4);
        for (std::uint64_t i = 0, n = rd(b, end + 10, 2); i < n; ++i)
        {
            ZipEntry e;
            e.central = pos;
            e.method = std::uint16_t(rd(b, pos + 10, 2));
            e.crc = std::uint32_t(rd(b, pos + 16, 4));
            e.size = rd(b, pos + 24, 4);
            const auto nameLen = rd(b, pos + 28, 2);
            e.local = rd(b, pos + 42, 4);
            e.name = b.substr(pos + 46, nameLen);
            e.data = e.local + 30 + rd(b, e.local + 26, 2) + rd(b, e.local + 28, 2);
            e.raw = b.substr(e.data, rd(b, pos + 20, 4));
            pos += 46 + nameLen + rd(b, pos + 30, 2) + rd(b, pos + 32, 2);
            out.push_back(e);
        }
        return out;
    }

    /** A plain zip as Python's zipfile writes it: sizes in the local headers, no descriptors, no zip64. */
    std::string writeZip(const std::vector<ZipEntry> &entries)
    {
        std::string out, central;
        std::uint64_t count = 0;
        for (const auto &e : entries)
        {
            const std::uint64_t local = out.size();
            auto common = [&](std::string &s) {
                put(s, 20, 2);
                put(s, e.flags, 2);
                put(s, e.method, 2);
                put(s, 0, 4);  // time, date
                put(s, e.crc, 4);
                put(s, e.raw.size(), 4);
                put(s, e.size, 4);
                put(s, e.name.size(), 2);
                put(s, 0, 2);  // extra
            };
            put(out, 0x04034b50, 4);
            common(out);
            out += e.name + e.raw;
            for (int c = 0; c < e.centralCopies; ++c, ++count)
            {
                put(central, 0x02014b50, 4);
                put(central, 20, 2);
                common(central);
                put(central, 0, 6);  // comment length, disk, internal attributes
                put(central, 0, 4);  // external attributes
                put(central, local, 4);
                central += e.name;
            }
        }
        const std::uint64_t at = out.size();
        out += central;
        put(out, 0x06054b50, 4);
        put(out, 0, 4);
        put(out, count, 2);
        put(out, count, 2);
        put(out, central.size(), 4);
        put(out, at, 4);
        put(out, 0, 2);
        return out;
    }

    template <class Entries>  // std::vector<ZipEntry>, const or not
    auto &entry(Entries &entries, const std::string &name)
    {
        for (auto &e : entries)
            if (e.name == name)
                return e;
        throw std::runtime_error("test archive has no entry " + name);
    }
    void setStored(ZipEntry &e, const std::string &data)
    {
        e.raw = data;
        e.size = data.size();
        e.method = 0;
        e.crc = crc32(data);
    }

    const std::string &smallModel()
    {
        static const std::string bytes = readAll(SMALL_MODEL);
        return bytes;
    }
    std::vector<ZipEntry> smallModelEntries()
    {
        return readZip(smallModel());
    }
    /** The small model rewritten with @p name's data replaced (consistent CRC). */
    std::string withEntry(const std::string &name, const std::string &data)
    {
        auto entries = smallModelEntries();
        setStored(entry(entries, name), data);
        return writeZip(entries);
    }

    /** A string literal with its embedded NUL bytes. */
    template <std::size_t N>
    std::string lit(const char (&s)[N])
    {
        return std::string(s, N - 1);
    }

    /** A pickled BINUNICODE string. */
    std::string unicode(const std::string &s)
    {
        std::string out = "X";
        put(out, s.size(), 4);
        return out + s;
    }

    /** The InputError message, or a test failure when the input is accepted or another type is thrown. */
    std::string refusal(const std::function<void()> &check)
    {
        try
        {
            check();
        }
        catch (const avin::InputError &e)
        {
            return e.what();
        }
        catch (const std::exception &e)
        {
            ADD_FAILURE() << "not an InputError: " << e.what();
            return "<other exception>";
        }
        ADD_FAILURE() << "accepted";
        return "<accepted>";
    }
    std::string refusalOf(const std::string &bytes)
    {
        return refusal([&] { checkTorchArchiveBytes("fixture.pt", bytes, "model"); });
    }
}  // namespace

TEST(ArchiveCheck, Crc32KnownValues)
{
    EXPECT_EQ(crc32(""), 0u);
    EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
    EXPECT_EQ(crc32("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
}

TEST(ArchiveCheck, EveryShippedModelAndCheckpointPasses)
{
    int models = 0, checkpoints = 0;
    for (const auto &f : fs::directory_iterator(SOURCE_DIR + "/models"))
    {
        const std::string p = f.path().string(), ext = f.path().extension().string();
        if (ext != ".pt" && ext != ".ckpt")
            continue;
        (ext == ".pt" ? models : checkpoints)++;
        EXPECT_NO_THROW(checkTorchArchive(p, ext == ".pt" ? "model" : "checkpoint")) << p;
    }
    EXPECT_GT(models, 0);
    EXPECT_GT(checkpoints, 0);
    const std::string bytes = readCheckedTorchArchive(SMALL_MODEL, "model");
    EXPECT_EQ(bytes, smallModel());
}

TEST(ArchiveCheck, RewrittenArchiveStillPasses)
{
    // The control for the tests below: our writer's archive (no descriptors, no zip64) is accepted.
    const auto entries = smallModelEntries();
    ASSERT_EQ(entry(entries, DEFLATED_CODE).method, 8);
    EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", writeZip(entries)));
    // A deflated code entry of our own (fixed Huffman codes) inflates and passes too.
    auto withCode = entries;
    auto &code = entry(withCode, DEFLATED_CODE);
    code.raw = std::string("\x4b\x49\x4d\x53\x48\xcb\x2f\x2a\x4f\x2c\x4a\xd1\x28\x4e\xcd\x49\xd3\xb4\xe2\x52"
                           "\x50\x28\x4a\x2d\x29\x2d\xca\x53\x00\xf1\xf5\x2a\x14\xb4\xd1\x19\x5c\x00",
                           38);
    code.size = 53;
    code.crc = crc32("def forward(self):\n  return self.x + self.x + self.x\n");
    EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", writeZip(withCode)));
    code.raw[20] ^= 0x10;
    EXPECT_CONTAINS(refusalOf(writeZip(withCode)), DEFLATED_CODE);
}

TEST(ArchiveCheck, EmptiedOrShortTensorRecordIsRefusedNamingIt)
{
    for (const std::string &file : {SMALL_MODEL, SMALL_CHECKPOINT})
    {
        auto entries = readZip(readAll(file));
        auto &record = entry(entries, "archive/data/6");
        ASSERT_EQ(record.size, 10800u);  // 2700 floats
        const std::string full = record.raw;
        TempDir dir;
        setStored(record, "");
        writeAll(dir / "emptied.pt", writeZip(entries));
        const std::string msg = refusal([&] { checkTorchArchive((dir / "emptied.pt").string(), "model"); });
        EXPECT_CONTAINS(msg, (dir / "emptied.pt").string());
        EXPECT_CONTAINS(msg, "archive/data/6:");
        EXPECT_CONTAINS(msg, "holds 0 bytes");
        EXPECT_CONTAINS(msg, "2700 elements");
        setStored(record, full.substr(0, full.size() - 1));
        EXPECT_CONTAINS(refusalOf(writeZip(entries)), "archive/data/6: tensor record holds 10799 bytes");
        setStored(record, full + "extra");  // longer than declared is harmless
        EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", writeZip(entries)));
    }
}

TEST(ArchiveCheck, MissingTensorRecordAndViewBeyondStorageAreRefused)
{
    auto entries = smallModelEntries();
    entries.erase(entries.begin() + 3);  // archive/data/3
    EXPECT_CONTAINS(refusalOf(writeZip(entries)), "archive/data/3: tensor record is missing");

    // First tensor: 81 floats viewed as 9x1x3x3; as 9x2x3x3 it would read 162.
    const auto all = smallModelEntries();
    std::string pickle = entry(all, "archive/data.pkl").raw;
    const std::string sizes("K\x09K\x01K\x03K\x03t", 9);
    const auto at = pickle.find(sizes);
    ASSERT_NE(at, std::string::npos);
    pickle[at + 3] = 2;
    const std::string msg = refusalOf(withEntry("archive/data.pkl", pickle));
    EXPECT_CONTAINS(msg, "archive/data.pkl: a tensor view reads beyond its storage '0' of 81 elements");
}

TEST(ArchiveCheck, ChangedBytesFailTheCrcCheck)
{
    const auto entries = smallModelEntries();
    for (const std::string &name : {STORED_CODE, std::string("archive/data/7"), std::string("archive/data.pkl")})
    {
        const auto &e = entry(entries, name);
        ASSERT_EQ(e.method, 0) << name;
        std::string bytes = smallModel();
        bytes[e.data + e.raw.size() / 2] ^= 0x01;
        const std::string msg = refusalOf(bytes);
        EXPECT_CONTAINS(msg, "fixture.pt:" + name + ": CRC-32 mismatch");
    }
    // A changed byte inside deflated code: a decoding error or a CRC mismatch, naming the entry.
    const auto &d = entry(entries, DEFLATED_CODE);
    for (std::size_t i = 0; i < d.raw.size(); i += 7)
    {
        std::string bytes = smallModel();
        bytes[d.data + i] ^= 0x20;
        EXPECT_CONTAINS(refusalOf(bytes), "fixture.pt:" + DEFLATED_CODE + ": ");
    }
}

TEST(ArchiveCheck, CodeMustBeUtf8Text)
{
    const std::string good = "class Module(Module):\n  weight : Tensor  # caf\xc3\xa9\n";
    EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", withEntry(STORED_CODE, good)));
    for (const std::string &bad : {std::string("class M\xff:\n"), std::string("class M\0:\n", 10),
                                   std::string("x = '\xc0\xaf'\n"), std::string("x = '\xed\xa0\x80'\n"),
                                   std::string("x = '\xe2\x82'")})
    {
        const std::string msg = refusalOf(withEntry(STORED_CODE, bad));
        EXPECT_CONTAINS(msg, STORED_CODE + ": TorchScript code is not valid UTF-8 text");
    }
}

TEST(ArchiveCheck, TruncatedCopiesAreRefused)
{
    const std::string &bytes = smallModel();
    std::vector<std::size_t> lengths;
    for (std::size_t n = 0; n < bytes.size(); n += bytes.size() / 97)
        lengths.push_back(n);
    for (std::size_t cut = 1; cut <= 160; ++cut)  // the end records and the last directory entries
        lengths.push_back(bytes.size() - cut);
    for (const auto n : lengths)
        refusalOf(bytes.substr(0, n));
    TempDir dir;
    writeAll(dir / "truncated.pt", bytes.substr(0, bytes.size() / 2));
    EXPECT_CONTAINS(refusal([&] { checkTorchArchive((dir / "truncated.pt").string(), "model"); }),
                    "no zip end-of-central-directory record");
}

TEST(ArchiveCheck, GarbageEmptyAndForeignFilesAreRefused)
{
    TempDir dir;
    writeAll(dir / "empty.pt", "");
    EXPECT_CONTAINS(refusal([&] { checkTorchArchive((dir / "empty.pt").string(), "model"); }), "empty");
    std::string garbage;
    std::uint32_t x = 12345;
    for (int i = 0; i < 4096; ++i)
        garbage += char((x = x * 1103515245u + 12345u) >> 24);
    writeAll(dir / "garbage.pt", garbage);
    EXPECT_CONTAINS(refusal([&] { checkTorchArchive((dir / "garbage.pt").string(), "model"); }), "garbage.pt");
    refusalOf("PK");
    refusalOf(smallModel() + "trailing bytes");
    refusalOf(garbage + smallModel());  // offsets no longer match
    // A valid zip that is not a LibTorch archive.
    ZipEntry text;
    text.name = "notes.txt";
    setStored(text, "hello");
    EXPECT_CONTAINS(refusalOf(writeZip({text})), "not inside an archive folder");
    text.name = "archive/notes.txt";
    EXPECT_CONTAINS(refusalOf(writeZip({text})), "archive/data.pkl: missing");
    EXPECT_CONTAINS(refusal([&] { checkTorchArchive((dir / "absent.pt").string(), "model file"); }),
                    "absent.pt: cannot open model file: No such file");
}

TEST(ArchiveCheck, NonRegularFilesAreRefusedWithoutOpening)
{
    TempDir dir;
    fs::create_directory(dir / "adir.pt");
    EXPECT_CONTAINS(refusal([&] { checkTorchArchive((dir / "adir.pt").string(), "model"); }), "is a directory");
    ASSERT_EQ(::mkfifo((dir / "fifo.pt").c_str(), 0600), 0);
    EXPECT_CONTAINS(refusal([&] { checkTorchArchive((dir / "fifo.pt").string(), "model"); }), "is a FIFO");
    if (fs::exists("/dev/zero"))  // a device that never ends
    {
        EXPECT_CONTAINS(refusal([&] { checkTorchArchive("/dev/zero", "model"); }), "is a device");
    }
    fs::create_symlink(SMALL_MODEL, dir / "link.pt");  // a link to a regular file is fine
    EXPECT_NO_THROW(checkTorchArchive((dir / "link.pt").string(), "model"));
}

TEST(ArchiveCheck, CompressedAndEncryptedEntriesAreRefused)
{
    auto entries = smallModelEntries();
    auto &pkl = entry(entries, "archive/data.pkl");
    // Deflate with one stored block: valid deflate data, but LibTorch never compresses pickles.
    const std::string data = pkl.raw;
    std::string block("\x01", 1);
    put(block, data.size(), 2);
    put(block, ~data.size() & 0xffff, 2);
    pkl.raw = block + data;
    pkl.method = 8;
    EXPECT_CONTAINS(refusalOf(writeZip(entries)), "archive/data.pkl: is compressed");
    auto &code = entry(entries, STORED_CODE);
    code.method = 12;  // bzip2
    EXPECT_CONTAINS(refusalOf(writeZip(entries)), STORED_CODE + ": uses compression method 12");
    entries = smallModelEntries();
    entry(entries, STORED_CODE).flags |= 1;
    EXPECT_CONTAINS(refusalOf(writeZip(entries)), STORED_CODE + ": is encrypted");
}

TEST(ArchiveCheck, StructuralDamageIsRefused)
{
    const auto entries = smallModelEntries();
    const auto &code = entry(entries, STORED_CODE);
    std::string bytes = smallModel();
    bytes[code.local + 30 + 9] ^= 0x02;  // the name in the local header
    EXPECT_CONTAINS(refusalOf(bytes), STORED_CODE + ": local header names a different entry");
    bytes = smallModel();
    bytes[code.central + 20] ^= 0x01;  // compressed size in the central directory
    refusalOf(bytes);
    bytes = smallModel();
    bytes[code.data + code.raw.size() + 4] ^= 0x01;  // the CRC in the data descriptor
    EXPECT_CONTAINS(refusalOf(bytes), STORED_CODE + ": data descriptor");
    bytes = smallModel();
    bytes[bytes.size() - 22 + 10] ^= 0x01;  // entry count in the classic end record
    EXPECT_CONTAINS(refusalOf(bytes), "disagrees with the zip64 end record");

    auto copy = entries;
    entry(copy, STORED_CODE).centralCopies = 2;  // two directory entries share one local header
    EXPECT_CONTAINS(refusalOf(writeZip(copy)), "overlaps entry");
    copy = entries;
    copy.push_back(entries.back());  // the same name twice
    EXPECT_CONTAINS(refusalOf(writeZip(copy)), "archive/version: appears twice");
    copy = entries;
    copy.push_back(entries.back());
    copy.back().name = "other/version";
    EXPECT_CONTAINS(refusalOf(writeZip(copy)), "other/version: lies outside the archive folder");
    copy = entries;
    setStored(entry(copy, "archive/version"), "three\n");
    EXPECT_CONTAINS(refusalOf(writeZip(copy)), "archive/version: is not a format version number");
}

TEST(ArchiveCheck, MalformedPicklesAreRefused)
{
    const std::string storage = "(" + unicode("storage");
    const std::string rest = unicode("0") + unicode("cpu") + "K\x01tQ.";  // key, location, numel
    const std::pair<std::string, std::string> cases[] = {
        {std::string("\x80\x02\xff.", 4), "unsupported pickle opcode 0xff"},
        {std::string("\x80\x02)", 3), "ends before its STOP"},
        {std::string("\x80\x02)..", 5), "data follows"},
        {std::string("\x80\x02)") + std::string(100, '\x85') + ".", "nest deeper"},
        {std::string("\x80\x02t.", 4), "MARK"},
        {std::string("\x80\x02h\x05.", 5), "memo entry 5"},
        {std::string("\x80\x02((((N.", 8), "unbalanced stack"},
        {std::string("\x80\x02N(0.", 6), "underflow"},
        {std::string("\x80\x02R.", 4), "underflow"},
        {std::string("\x80\x02X\xff\xff\xff\x7f" "abc.", 11), "ends inside"},
        {std::string("\x80\x02\x8a\x09", 4) + std::string(9, '\0') + ".", "wider than 64 bits"},
        {std::string("\x80\x02", 2) + storage + "K\x01tQ.", "malformed tensor storage reference"},
        {std::string("\x80\x02", 2) + storage + "ctorch\nFoo\x01Storage\n" + rest, "unknown tensor storage type 'torch Foo\\x01Storage'"},
        {std::string("\x80\x02", 2) + storage + "ctorch\nFloatStorage\n" + unicode("999") + unicode("cpu") + "K\x01tQ.",
         "archive/data/999: tensor record is missing"},
    };
    for (const auto &[pickle, problem] : cases)
    {
        const std::string msg = refusalOf(withEntry("archive/data.pkl", pickle));
        EXPECT_CONTAINS(msg, problem);
        EXPECT_TRUE(msg.find("archive/data.pkl") != std::string::npos || msg.find("archive/data/999") != std::string::npos)
            << msg;
    }
    // A valid reference whose record exists passes; inside debug info it does not belong.
    const std::string ok = std::string("\x80\x02", 2) + storage + "ctorch\nFloatStorage\n" + rest;
    EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", withEntry("archive/data.pkl", ok)));
    EXPECT_CONTAINS(refusalOf(withEntry("archive/code/__torch__.py.debug_pkl", ok)), "never does");
    // constants.pkl tensors live in constants/ (or data/).
    const std::string constant = std::string("\x80\x02", 2) + storage + "ctorch\nFloatStorage\n" + unicode("77") + unicode("cpu") + "K\x01tQ.";
    EXPECT_CONTAINS(refusalOf(withEntry("archive/constants.pkl", constant)), "archive/constants/77: tensor record is missing");
}

TEST(ArchiveCheck, ScannerAcceptsTheProtocol2OpcodesLibTorchUses)
{
    // A valid pickle with each supported opcode once (the control for MalformedPicklesAreRefused).
    const auto key = [](const char *k) { return unicode(k); };
    std::string long8 = lit("\x8a\x08"), binunicode8 = lit("\x8d"), binfloat = lit("G");
    put(long8, 0x0102030405060708ull, 8);
    put(binunicode8, 1, 8);
    put(binfloat, 0x3ff0000000000000ull, 8);
    const std::string tensor = "ctorch._utils\n_rebuild_tensor_v2\n((" + unicode("storage") + "ctorch\nFloatStorage\n" +
                               unicode("0") + unicode("cpu") + lit("KQtQK\x00") + lit("K\x09K\x09\x86K\x09K\x01\x86\x89") +
                               "ccollections\nOrderedDict\n)RtR";
    const std::string pickle =
        lit("\x80\x02}q\x00(") + key("a") + lit("K\x01") + lit("\x8c\x01" "bM\x00\x01") + binunicode8 + "c" +
        lit("J\xff\xff\xff\xff") + lit("U\x01" "d\x8a\x02\x00\x80") + key("e") + binfloat + key("f") + "N" + key("g") +
        "\x88" + key("h") + "\x89" + key("i") + lit("]K\x01" "a(K\x02K\x03" "e") + key("j") + lit("(K\x01K\x02l") +
        key("k") + "(" + key("x") + lit("K\x01" "d") + key("l") + "}" + key("y") + "Ns" + key("m") +
        lit("K\x01K\x02\x86") + key("n") + lit("K\x01\x85") + key("o") + lit("K\x01K\x02K\x03\x87") + key("p") +
        lit("h\x00") + key("q") + lit("K\x07r\x05\x00\x00\x00") + key("r") + lit("j\x05\x00\x00\x00") + key("s") +
        lit("K\x01\x94") + key("t") + lit("K\x01K\x02" "0") + key("u") + lit("K\x01(K\x02K\x03" "1") + key("v") +
        tensor + key("w") + "cfoo\nBar\n)\x81}b" + key("z") + long8 + "u.";
    EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", withEntry("archive/data.pkl", pickle)));
    // The same tensor viewed as 9x10 needs 90 of the 81 floats.
    std::string wide = pickle;
    const auto at = wide.find(lit("K\x09K\x09\x86"));
    ASSERT_NE(at, std::string::npos);
    wide[at + 3] = 10;
    EXPECT_CONTAINS(refusalOf(withEntry("archive/data.pkl", wide)), "reads beyond its storage '0' of 81 elements");
    // Code deflated as one stored block, with a 4-byte UTF-8 character, inflates and passes.
    auto entries = smallModelEntries();
    auto &code = entry(entries, DEFLATED_CODE);
    const std::string text = "x = '\xf0\x9f\x98\x80'\n";
    code.raw = "\x01";
    put(code.raw, text.size(), 2);
    put(code.raw, ~text.size() & 0xffff, 2);
    code.raw += text;
    code.size = text.size();
    code.crc = crc32(text);
    EXPECT_NO_THROW(checkTorchArchiveBytes("fixture.pt", writeZip(entries)));
    code.raw += "x";  // data after the final block
    EXPECT_CONTAINS(refusalOf(writeZip(entries)), DEFLATED_CODE + ": compressed data is damaged");
}

TEST(ArchiveCheck, MessagesNeverEchoRawBytes)
{
    auto entries = smallModelEntries();
    ZipEntry odd;
    odd.name = "archive/\x01\xff\x1b[2J";
    setStored(odd, "x");
    entries.push_back(odd);
    const std::string msg = refusalOf(writeZip(entries));
    EXPECT_CONTAINS(msg, "archive/\\x01\\xff\\x1b[2J");
    for (const char c : msg)
        EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "raw byte " << int(static_cast<unsigned char>(c)) << " in: " << msg;
}
