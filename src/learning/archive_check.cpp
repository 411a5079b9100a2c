// Torch-free checks of LibTorch archives (see archive_check.h). No Torch header on purpose: the
// checker also builds alone into a fuzzer and the Torch-free tests.
#include "avin/learning/archive_check.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <map>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "avin/grid/error.h"

namespace avin::learning
{
    namespace
    {
        // ---------------------------------------------------------------- small helpers

        // CRC-32 tables for slicing-by-8 (t[0] is the classic byte table): 8 bytes per step keeps the
        // check of a multi-MB archive at a few milliseconds.
        using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;
        constexpr CrcTables makeCrcTables()
        {
            CrcTables t{};
            for (std::uint32_t i = 0; i < 256; ++i)
            {
                std::uint32_t c = i;
                for (int k = 0; k < 8; ++k)
                    c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
                t[0][i] = c;
            }
            for (std::size_t k = 1; k < 8; ++k)
                for (std::size_t i = 0; i < 256; ++i)
                    t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xffu];
            return t;
        }
        constexpr CrcTables CRC_TABLES = makeCrcTables();

        std::uint32_t word(const unsigned char *p)
        {
            return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
        }

        /** An entry name fit for a message: printable ASCII as is, other bytes as \xNN, bounded. */
        std::string printable(std::string_view s)
        {
            static const char *hex = "0123456789abcdef";
            std::string out;
            for (unsigned char c : s)
            {
                if (out.size() >= 200)
                    return out + "...";
                if (c >= 0x20 && c < 0x7f && c != '\\')
                    out += char(c);
                else
                    out += std::string("\\x") + hex[c >> 4] + hex[c & 15];
            }
            return out;
        }

        std::uint64_t littleEndian(std::string_view b, std::uint64_t at, int n)
        {
            std::uint64_t v = 0;
            for (int i = n - 1; i >= 0; --i)
                v = (v << 8) | static_cast<unsigned char>(b[at + i]);
            return v;
        }

        bool startsWith(std::string_view s, std::string_view prefix)
        {
            return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
        }
        bool endsWith(std::string_view s, std::string_view suffix)
        {
            return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
        }

        /** Offset of the first byte that is not UTF-8 printable text (tab, newline, CR allowed), or npos. */
        std::size_t firstNonText(std::string_view s)
        {
            static const std::uint32_t minimum[4] = {0, 0x80, 0x800, 0x10000};
            std::size_t i = 0;
            while (i < s.size())
            {
                const unsigned char c = s[i];
                if (c < 0x80)
                {
                    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
                        return i;
                    ++i;
                    continue;
                }
                std::size_t n = 0;
                std::uint32_t cp = 0;
                if (c >= 0xc2 && c <= 0xdf)
                    n = 1, cp = c & 0x1fu;
                else if (c >= 0xe0 && c <= 0xef)
                    n = 2, cp = c & 0x0fu;
                else if (c >= 0xf0 && c <= 0xf4)
                    n = 3, cp = c & 0x07u;
                else
                    return i;
                if (s.size() - i <= n)
                    return i;
                for (std::size_t k = 1; k <= n; ++k)
                {
                    const unsigned char d = s[i + k];
                    if ((d & 0xc0) != 0x80)
                        return i;
                    cp = (cp << 6) | (d & 0x3fu);
                }
                // Overlong forms, surrogates, beyond U+10FFFF and the C1 controls are not text.
                if (cp < minimum[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp < 0xa0))
                    return i;
                i += n + 1;
            }
            return std::string_view::npos;
        }

        // ---------------------------------------------------------------- inflate (RFC 1951)
        // A small, bounded decoder after Mark Adler's puff.c: LibTorch deflates the TorchScript
        // sources, and their CRC can only be checked on the inflated bytes. The output never grows
        // beyond the size the central directory declares.

        struct DeflateError
        {
            const char *why;
        };

        constexpr int MAX_BITS = 15;
        constexpr int MAX_LIT_CODES = 286, MAX_DIST_CODES = 30, FIXED_LIT_CODES = 288;

        struct Huffman
        {
            std::array<short, MAX_BITS + 1> count{};
            std::array<short, FIXED_LIT_CODES> symbol{};
        };

        /** Canonical code from code lengths; returns 0 if complete, > 0 if incomplete, < 0 if over-subscribed. */
        int construct(Huffman &h, const short *length, int n)
        {
            h.count.fill(0);
            for (int s = 0; s < n; ++s)
                h.count[length[s]]++;
            if (h.count[0] == n)
                return 0;
            int left = 1;
            for (int len = 1; len <= MAX_BITS; ++len)
            {
                left <<= 1;
                left -= h.count[len];
                if (left < 0)
                    return left;
            }
            std::array<short, MAX_BITS + 1> offs{};
            for (int len = 1; len < MAX_BITS; ++len)
                offs[len + 1] = short(offs[len] + h.count[len]);
            for (int s = 0; s < n; ++s)
                if (length[s] != 0)
                    h.symbol[offs[length[s]]++] = short(s);
            return left;
        }

        class Inflater
        {
        public:
            Inflater(std::string_view in, std::uint64_t size, std::string &out) : in_(in), limit_(size), out_(out)
            {
                out_.clear();
                out_.reserve(size);
            }
            void run()
            {
                int last = 0;
                do
                {
                    last = bits(1);
                    const int type = bits(2);
                    if (type == 0)
                        stored();
                    else if (type == 1)
                        fixed();
                    else if (type == 2)
                        dynamic();
                    else
                        throw DeflateError{"invalid deflate block type"};
                } while (!last);
                if (pos_ != in_.size())
                    throw DeflateError{"compressed data continues after the final deflate block"};
                if (out_.size() != limit_)
                    throw DeflateError{"inflates to fewer bytes than the central directory declares"};
            }

        private:
            int bits(int need)
            {
                std::uint32_t val = bitBuf_;
                while (bitCount_ < need)
                {
                    if (pos_ == in_.size())
                        throw DeflateError{"compressed data ends early"};
                    val |= std::uint32_t(static_cast<unsigned char>(in_[pos_++])) << bitCount_;
                    bitCount_ += 8;
                }
                bitBuf_ = val >> need;
                bitCount_ -= need;
                return int(val & ((1u << need) - 1u));
            }
            void emit(char c)
            {
                if (out_.size() >= limit_)
                    throw DeflateError{"inflates to more bytes than the central directory declares"};
                out_.push_back(c);
            }
            void stored()
            {
                bitBuf_ = 0;  // a stored block starts on a byte boundary
                bitCount_ = 0;
                if (in_.size() - pos_ < 4)
                    throw DeflateError{"compressed data ends early"};
                const auto len = std::size_t(littleEndian(in_, pos_, 2));
                if (littleEndian(in_, pos_ + 2, 2) != (~len & 0xffffu))
                    throw DeflateError{"stored deflate block has a bad length"};
                pos_ += 4;
                if (in_.size() - pos_ < len)
                    throw DeflateError{"compressed data ends early"};
                for (std::size_t i = 0; i < len; ++i)
                    emit(in_[pos_ + i]);
                pos_ += len;
            }
            int decode(const Huffman &h)
            {
                int code = 0, first = 0, index = 0;
                for (int len = 1; len <= MAX_BITS; ++len)
                {
                    code |= bits(1);
                    const int count = h.count[len];
                    if (code - count < first)
                        return h.symbol[index + (code - first)];
                    index += count;
                    first += count;
                    first <<= 1;
                    code <<= 1;
                }
                throw DeflateError{"invalid Huffman code"};
            }
            void codes(const Huffman &lit, const Huffman &dist);
            void fixed();
            void dynamic();

            std::string_view in_;
            std::size_t pos_ = 0;
            std::uint32_t bitBuf_ = 0;
            int bitCount_ = 0;
            std::uint64_t limit_;
            std::string &out_;
        };

        void Inflater::codes(const Huffman &lit, const Huffman &dist)
        {
            static const short lengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
            static const short lengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
            static const short distBase[30] = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
                                               193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
            static const short distExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6,
                                                6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
            int symbol = 0;
            do
            {
                symbol = decode(lit);
                if (symbol < 256)
                    emit(char(symbol));
                else if (symbol > 256)
                {
                    const int ls = symbol - 257;
                    if (ls >= 29)
                        throw DeflateError{"invalid deflate length code"};
                    const int len = lengthBase[ls] + bits(lengthExtra[ls]);
                    const int ds = decode(dist);
                    if (ds >= 30)
                        throw DeflateError{"invalid deflate distance code"};
                    const std::size_t back = std::size_t(distBase[ds]) + std::size_t(bits(distExtra[ds]));
                    if (back > out_.size())
                        throw DeflateError{"deflate distance reaches before the start of the data"};
                    for (int k = 0; k < len; ++k)
                    {
                        const char c = out_[out_.size() - back];
                        emit(c);
                    }
                }
            } while (symbol != 256);
        }

        void Inflater::fixed()
        {
            short lengths[FIXED_LIT_CODES];
            int s = 0;
            for (; s < 144; ++s)
                lengths[s] = 8;
            for (; s < 256; ++s)
                lengths[s] = 9;
            for (; s < 280; ++s)
                lengths[s] = 7;
            for (; s < FIXED_LIT_CODES; ++s)
                lengths[s] = 8;
            Huffman lit, dist;
            construct(lit, lengths, FIXED_LIT_CODES);
            for (s = 0; s < MAX_DIST_CODES; ++s)
                lengths[s] = 5;
            construct(dist, lengths, MAX_DIST_CODES);
            codes(lit, dist);
        }

        void Inflater::dynamic()
        {
            static const short order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
            short lengths[MAX_LIT_CODES + MAX_DIST_CODES] = {};
            const int nlen = bits(5) + 257, ndist = bits(5) + 1, ncode = bits(4) + 4;
            if (nlen > MAX_LIT_CODES || ndist > MAX_DIST_CODES)
                throw DeflateError{"deflate block declares too many codes"};
            for (int i = 0; i < ncode; ++i)
                lengths[order[i]] = short(bits(3));
            Huffman lit, dist;
            if (construct(lit, lengths, 19) != 0)  // the code-length code must be complete
                throw DeflateError{"invalid deflate code-length code"};
            int index = 0;
            while (index < nlen + ndist)
            {
                int symbol = decode(lit);
                if (symbol < 16)
                {
                    lengths[index++] = short(symbol);
                    continue;
                }
                short len = 0;
                if (symbol == 16)
                {
                    if (index == 0)
                        throw DeflateError{"deflate repeat code with nothing to repeat"};
                    len = lengths[index - 1];
                    symbol = 3 + bits(2);
                }
                else
                    symbol = symbol == 17 ? 3 + bits(3) : 11 + bits(7);
                if (index + symbol > nlen + ndist)
                    throw DeflateError{"deflate code lengths overflow"};
                while (symbol--)
                    lengths[index++] = len;
            }
            if (lengths[256] == 0)
                throw DeflateError{"deflate block has no end-of-block code"};
            // Incomplete codes are allowed only for a single code of length 1 (RFC 1951, as puff).
            int err = construct(lit, lengths, nlen);
            if (err < 0 || (err > 0 && nlen != lit.count[0] + lit.count[1]))
                throw DeflateError{"invalid deflate literal/length code"};
            err = construct(dist, lengths + nlen, ndist);
            if (err < 0 || (err > 0 && ndist != dist.count[0] + dist.count[1]))
                throw DeflateError{"invalid deflate distance code"};
            codes(lit, dist);
        }

        // ---------------------------------------------------------------- pickle scanning

        /** What the scanner keeps of a pickled value: only what the tensor checks need. */
        struct Value
        {
            enum class Kind : std::uint8_t
            {
                Other,
                Int,
                String,
                Global,
                Storage,
                Tuple
            };
            Kind kind = Kind::Other;
            int depth = 0;               // tuple nesting, bounded so destruction never recurses deeply
            std::int64_t num = 0;        // Int: the value; Storage: numel
            std::int64_t elemSize = 0;   // Storage: bytes per element
            std::shared_ptr<const std::string> text;           // String (short ones), Global, Storage key
            std::shared_ptr<const std::vector<Value>> items;   // Tuple
        };

        // Values, MARKs and memo entries a pickle may create: bounds memory (< 100 bytes each, so a
        // few hundred MB at most) whatever the input; this project's largest data.pkl creates ~10 000.
        constexpr std::size_t MAX_PICKLE_VALUES = std::size_t(1) << 21;
        constexpr int MAX_TUPLE_DEPTH = 64;
        constexpr std::size_t MAX_KEPT_STRING = 256;  // longer strings are never keys, types or locations
        constexpr std::size_t MAX_GLOBAL_LINE = 1024;

        int storageElementSize(std::string_view global)
        {
            static const std::pair<const char *, int> types[] = {
                {"torch FloatStorage", 4},     {"torch DoubleStorage", 8},      {"torch HalfStorage", 2},
                {"torch BFloat16Storage", 2},  {"torch LongStorage", 8},        {"torch IntStorage", 4},
                {"torch ShortStorage", 2},     {"torch CharStorage", 1},        {"torch ByteStorage", 1},
                {"torch BoolStorage", 1},      {"torch ComplexHalfStorage", 4}, {"torch ComplexFloatStorage", 8},
                {"torch ComplexDoubleStorage", 16}, {"torch QInt8Storage", 1},  {"torch QUInt8Storage", 1},
                {"torch QInt32Storage", 4},    {"torch QUInt4x2Storage", 1},    {"torch QUInt2x4Storage", 1}};
            for (const auto &t : types)
                if (global == t.first)
                    return t.second;
            return 0;
        }

        /** Where a pickle's tensor records live, and their sizes. */
        struct TensorRecords
        {
            std::vector<std::string> folders;  // tried in order; empty: this pickle holds no tensors
            const std::map<std::string, std::uint64_t> *sizes = nullptr;
        };

        class PickleScanner
        {
        public:
            PickleScanner(const std::string &source, const std::string &entry, std::string_view in, TensorRecords records)
              : source_(source), entry_(entry), in_(in), records_(std::move(records))
            {
            }
            void run();

        private:
            [[noreturn]] void fail(const std::string &problem) const
            {
                throw InputError(source_, printable(entry_),
                                 problem + " (pickle byte " + std::to_string(opAt_) + ")");
            }
            std::string_view take(std::uint64_t n)
            {
                if (in_.size() - pos_ < n)
                    fail("pickle ends inside an opcode's argument");
                const auto s = in_.substr(pos_, n);
                pos_ += n;
                return s;
            }
            std::uint64_t uint(int n)
            {
                return littleEndian(take(n), 0, n);
            }
            std::size_t fence() const
            {
                return marks_.empty() ? 0 : marks_.back();
            }
            void spend()
            {
                if (++created_ > MAX_PICKLE_VALUES)
                    fail("pickle creates more than " + std::to_string(MAX_PICKLE_VALUES) + " values");
            }
            void push(Value v)
            {
                spend();
                stack_.push_back(std::move(v));
            }
            Value pop()
            {
                if (stack_.size() <= fence())
                    fail("pickle stack underflow");
                Value v = std::move(stack_.back());
                stack_.pop_back();
                return v;
            }
            const Value &top()
            {
                if (stack_.size() <= fence())
                    fail("pickle stack underflow");
                return stack_.back();
            }
            std::vector<Value> popToMark()
            {
                if (marks_.empty())
                    fail("pickle opcode needs a MARK that is not there");
                const std::size_t m = marks_.back();
                marks_.pop_back();
                std::vector<Value> items(std::make_move_iterator(stack_.begin() + std::ptrdiff_t(m)),
                                         std::make_move_iterator(stack_.end()));
                stack_.resize(m);
                return items;
            }
            void pushString(std::uint64_t length);
            void pushTuple(std::vector<Value> items);
            bool scalarOp(unsigned char op);
            bool containerOp(unsigned char op);
            bool memoOp(unsigned char op);
            bool objectOp(unsigned char op);
            Value persistentLoad(const Value &pid);
            void checkTensorView(const Value &args);

            const std::string &source_;
            const std::string &entry_;
            std::string_view in_;
            TensorRecords records_;
            std::size_t pos_ = 0, opAt_ = 0, created_ = 0;
            std::vector<Value> stack_;
            std::vector<std::size_t> marks_;
            std::unordered_map<std::uint32_t, Value> memo_;
        };

        void PickleScanner::run()
        {
            while (true)
            {
                opAt_ = pos_;
                if (pos_ == in_.size())
                    fail("pickle ends before its STOP opcode");
                const auto op = static_cast<unsigned char>(in_[pos_++]);
                if (op == '.')  // STOP
                {
                    if (pos_ != in_.size())
                        fail("data follows the pickle's STOP opcode");
                    if (!marks_.empty() || stack_.size() != 1)
                        fail("pickle stops with an unbalanced stack");
                    return;
                }
                if (!scalarOp(op) && !containerOp(op) && !memoOp(op) && !objectOp(op))
                {
                    static const char *hex = "0123456789abcdef";
                    fail(std::string("unsupported pickle opcode 0x") + hex[op >> 4] + hex[op & 15]);
                }
            }
        }

        void PickleScanner::pushString(std::uint64_t length)
        {
            const auto s = take(length);
            Value v;
            v.kind = Value::Kind::String;
            if (s.size() <= MAX_KEPT_STRING)
                v.text = std::make_shared<const std::string>(s);
            push(std::move(v));
        }

        void PickleScanner::pushTuple(std::vector<Value> items)
        {
            Value v;
            v.kind = Value::Kind::Tuple;
            for (const auto &i : items)
                v.depth = std::max(v.depth, i.depth + 1);
            if (v.depth > MAX_TUPLE_DEPTH)
                fail("pickle tuples nest deeper than " + std::to_string(MAX_TUPLE_DEPTH) + " levels");
            v.items = std::make_shared<const std::vector<Value>>(std::move(items));
            push(std::move(v));
        }

        /** Constants: ints, floats, booleans, None, strings, the protocol header. */
        bool PickleScanner::scalarOp(unsigned char op)
        {
            Value v;
            switch (op)
            {
            case 0x80:  // PROTO
                if (uint(1) > 5)
                    fail("unknown pickle protocol");
                return true;
            case 'N':     // NONE
            case 0x88:    // NEWTRUE
            case 0x89:    // NEWFALSE
                push(v);
                return true;
            case 'G':  // BINFLOAT
                take(8);
                push(v);
                return true;
            case 'J':  // BININT (signed 32 bit)
                v.num = std::int32_t(std::uint32_t(uint(4)));
                break;
            case 'K':  // BININT1
                v.num = std::int64_t(uint(1));
                break;
            case 'M':  // BININT2
                v.num = std::int64_t(uint(2));
                break;
            case 0x8a:  // LONG1: n-byte little-endian two's complement
            {
                const auto n = int(uint(1));
                if (n > 8)
                    fail("pickled integer is wider than 64 bits");
                const std::uint64_t raw = n == 0 ? 0 : uint(n);
                const bool negative = n > 0 && n < 8 && (raw >> (8 * n - 1)) & 1u;
                v.num = std::int64_t(negative ? raw | (~std::uint64_t(0) << (8 * n)) : raw);
                break;
            }
            case 'X':  // BINUNICODE
                pushString(uint(4));
                return true;
            case 0x8d:  // BINUNICODE8
                pushString(uint(8));
                return true;
            case 0x8c:  // SHORT_BINUNICODE
            case 'U':   // SHORT_BINSTRING
                pushString(uint(1));
                return true;
            default:
                return false;
            }
            v.kind = Value::Kind::Int;
            push(v);
            return true;
        }

        /** MARK, tuples, lists and dicts (list and dict contents are not kept). */
        bool PickleScanner::containerOp(unsigned char op)
        {
            switch (op)
            {
            case '(':  // MARK
                spend();
                marks_.push_back(stack_.size());
                return true;
            case ')':  // EMPTY_TUPLE
                pushTuple({});
                return true;
            case 't':  // TUPLE
                pushTuple(popToMark());
                return true;
            case 0x85:  // TUPLE1
            case 0x86:  // TUPLE2
            case 0x87:  // TUPLE3
            {
                std::vector<Value> items(std::size_t(op - 0x84));
                for (auto i = items.size(); i-- > 0;)
                    items[i] = pop();
                pushTuple(std::move(items));
                return true;
            }
            case ']':  // EMPTY_LIST
            case '}':  // EMPTY_DICT
                push(Value{});
                return true;
            case 'l':  // LIST
                popToMark();
                push(Value{});
                return true;
            case 'd':  // DICT
                if (popToMark().size() % 2 != 0)
                    fail("pickled dict has a key without a value");
                push(Value{});
                return true;
            case 'a':  // APPEND
                pop();
                top();
                return true;
            case 'e':  // APPENDS
                popToMark();
                top();
                return true;
            case 's':  // SETITEM
                pop();
                pop();
                top();
                return true;
            case 'u':  // SETITEMS
                if (popToMark().size() % 2 != 0)
                    fail("pickled dict has a key without a value");
                top();
                return true;
            case '0':  // POP
                pop();
                return true;
            case '1':  // POP_MARK
                popToMark();
                return true;
            default:
                return false;
            }
        }

        /** The memo: PUT keeps the top value under an id, GET pushes a copy (shared, never deep). */
        bool PickleScanner::memoOp(unsigned char op)
        {
            std::uint32_t id = 0;
            switch (op)
            {
            case 'q':  // BINPUT
            case 'r':  // LONG_BINPUT
            case 0x94:  // MEMOIZE
            {
                id = op == 'q' ? std::uint32_t(uint(1)) : op == 'r' ? std::uint32_t(uint(4)) : std::uint32_t(memo_.size());
                const Value &v = top();
                spend();
                memo_[id] = v;
                return true;
            }
            case 'h':  // BINGET
            case 'j':  // LONG_BINGET
            {
                id = op == 'h' ? std::uint32_t(uint(1)) : std::uint32_t(uint(4));
                const auto it = memo_.find(id);
                if (it == memo_.end())
                    fail("pickle refers to memo entry " + std::to_string(id) + " that was never stored");
                push(it->second);
                return true;
            }
            default:
                return false;
            }
        }

        /** GLOBAL, object construction and LibTorch's persistent storage references. */
        bool PickleScanner::objectOp(unsigned char op)
        {
            switch (op)
            {
            case 'c':  // GLOBAL: "module\nname\n"
            {
                std::string text;
                for (int line = 0; line < 2; ++line)
                {
                    const auto rest = in_.substr(pos_, std::min<std::size_t>(in_.size() - pos_, MAX_GLOBAL_LINE + 1));
                    const auto nl = rest.find('\n');
                    if (nl == std::string_view::npos)
                        fail("pickled GLOBAL name is unterminated or too long");
                    text += (line ? " " : "") + std::string(rest.substr(0, nl));
                    pos_ += nl + 1;
                }
                Value v;
                v.kind = Value::Kind::Global;
                v.text = std::make_shared<const std::string>(std::move(text));
                push(std::move(v));
                return true;
            }
            case 'R':  // REDUCE: callable(*args)
            case 0x81:  // NEWOBJ: cls.__new__(cls, *args)
            {
                const Value args = pop();
                const Value callable = pop();
                if (args.kind != Value::Kind::Tuple)
                    fail("pickled call arguments are not a tuple");
                if (op == 'R' && callable.kind == Value::Kind::Global && *callable.text == "torch._utils _rebuild_tensor_v2")
                    checkTensorView(args);
                push(Value{});
                return true;
            }
            case 'b':  // BUILD: state applied to the object below it
                pop();
                top();
                return true;
            case 'Q':  // BINPERSID
            {
                const Value pid = pop();
                push(persistentLoad(pid));
                return true;
            }
            default:
                return false;
            }
        }

        /** ('storage', torch.<Type>Storage, key, location, numel): the record must hold numel elements. */
        Value PickleScanner::persistentLoad(const Value &pid)
        {
            if (records_.folders.empty())
                fail("pickle refers to a tensor record, which this entry never does");
            const auto *items = pid.kind == Value::Kind::Tuple ? pid.items.get() : nullptr;
            const auto isString = [&](std::size_t i) {
                return (*items)[i].kind == Value::Kind::String && (*items)[i].text;
            };
            if (!items || items->size() != 5 || !isString(0) || *(*items)[0].text != "storage" ||
                (*items)[1].kind != Value::Kind::Global || !isString(2) || !isString(3) ||
                (*items)[4].kind != Value::Kind::Int || (*items)[4].num < 0)
                fail("malformed tensor storage reference (expected ('storage', type, key, location, numel))");
            const std::string &type = *(*items)[1].text;
            const int elem = storageElementSize(type);
            if (elem == 0)
                fail("unknown tensor storage type '" + printable(type) + "'");
            const std::string &key = *(*items)[2].text;
            const std::int64_t numel = (*items)[4].num;
            const std::map<std::string, std::uint64_t>::value_type *record = nullptr;
            for (const auto &folder : records_.folders)
                if (const auto it = records_.sizes->find(folder + key); it != records_.sizes->end())
                {
                    record = &*it;
                    break;
                }
            if (!record)
                throw InputError(source_, printable(records_.folders.front() + key),
                                 "tensor record is missing (" + printable(entry_) + " refers to it)");
            if (std::uint64_t(numel) > record->second / std::uint64_t(elem))
                throw InputError(source_, printable(record->first),
                                 "tensor record holds " + std::to_string(record->second) + " bytes, but " +
                                     printable(entry_) + " declares " + std::to_string(numel) + " elements of " +
                                     std::to_string(elem) + " bytes (" + printable(type) + ")");
            Value v;
            v.kind = Value::Kind::Storage;
            v.num = numel;
            v.elemSize = elem;
            v.text = (*items)[2].text;
            return v;
        }

        /** _rebuild_tensor_v2(storage, offset, sizes, strides, ...): the view must fit its storage. */
        void PickleScanner::checkTensorView(const Value &args)
        {
            const auto &a = *args.items;
            const auto intTuple = [](const Value &v) {
                if (v.kind != Value::Kind::Tuple || v.items->size() > 64)
                    return false;
                return std::all_of(v.items->begin(), v.items->end(),
                                   [](const Value &x) { return x.kind == Value::Kind::Int && x.num >= 0; });
            };
            if (a.size() < 4 || a[0].kind != Value::Kind::Storage || a[1].kind != Value::Kind::Int || a[1].num < 0 ||
                !intTuple(a[2]) || !intTuple(a[3]) || a[2].items->size() != a[3].items->size())
                fail("malformed tensor (expected storage, offset, sizes and strides)");
            const auto &sizes = *a[2].items, &strides = *a[3].items;
            for (const auto &s : sizes)
                if (s.num == 0)
                    return;  // an empty tensor reads nothing
            std::uint64_t last = std::uint64_t(a[1].num);  // index of the last element the view reads
            bool overflow = false;
            for (std::size_t i = 0; i < sizes.size(); ++i)
            {
                std::uint64_t step = 0;
                overflow |= __builtin_mul_overflow(std::uint64_t(sizes[i].num - 1), std::uint64_t(strides[i].num), &step);
                overflow |= __builtin_add_overflow(last, step, &last);
            }
            if (overflow || last >= std::uint64_t(a[0].num))
                fail("a tensor view reads beyond its storage '" + printable(*a[0].text) + "' of " +
                     std::to_string(a[0].num) + " elements");
        }

        // ---------------------------------------------------------------- zip structure

        constexpr std::uint32_t LOCAL_SIG = 0x04034b50, CENTRAL_SIG = 0x02014b50, END_SIG = 0x06054b50;
        constexpr std::uint32_t ZIP64_END_SIG = 0x06064b50, ZIP64_LOCATOR_SIG = 0x07064b50, DESCRIPTOR_SIG = 0x08074b50;
        constexpr std::uint64_t END_SIZE = 22, CENTRAL_SIZE = 46, LOCAL_SIZE = 30, ZIP64_END_SIZE = 56, LOCATOR_SIZE = 20;
        constexpr std::uint16_t FLAG_DESCRIPTOR = 0x0008, FLAGS_ENCRYPTED = 0x0041, FLAG_MASKED_DIRECTORY = 0x2000;
        constexpr std::uint16_t METHOD_STORED = 0, METHOD_DEFLATED = 8;
        // Inflated TorchScript sources are a few KB; deflate expands at most ~1032:1.
        constexpr std::uint64_t MAX_INFLATED_BYTES = std::uint64_t(64) << 20;

        struct Entry
        {
            std::string name;
            std::uint16_t flags = 0, method = 0;
            std::uint32_t crc = 0;
            std::uint64_t compSize = 0, size = 0, local = 0;
            std::uint64_t data = 0, end = 0;  // where the data starts; where the entry (with descriptor) ends
        };

        struct Directory
        {
            std::uint64_t offset = 0, size = 0, count = 0;
            std::uint64_t end = 0;  // where the central directory must stop (zip64 or classic end record)
        };

        class ArchiveChecker
        {
        public:
            ArchiveChecker(const std::string &source, const std::string &what, std::string_view bytes)
              : source_(source), what_(what), b_(bytes)
            {
            }
            void run();

        private:
            [[noreturn]] void fail(const std::string &where, const std::string &problem) const
            {
                throw InputError(source_, where, problem);
            }
            bool fits(std::uint64_t at, std::uint64_t len, std::uint64_t limit) const
            {
                return at <= limit && len <= limit - at;
            }
            std::uint64_t le(std::uint64_t at, int n) const
            {
                return littleEndian(b_, at, n);
            }
            Directory findDirectory() const;
            Directory readEnd(std::uint64_t at) const;
            void readZip64End(Directory &d, std::uint64_t locator) const;
            Entry readCentralEntry(std::uint64_t &pos, const Directory &d, std::uint64_t index) const;
            void checkLocal(Entry &e, std::uint64_t limit) const;
            void checkDescriptor(Entry &e, std::uint64_t limit) const;
            void checkLayout(const std::vector<Entry> &entries) const;
            void checkNames(const std::vector<Entry> &entries);
            std::string_view contents(const Entry &e, std::string &scratch, bool verify) const;
            void checkContents(const Entry &e, std::string_view data) const;

            const std::string &source_;
            const std::string &what_;
            std::string_view b_;
            std::string prefix_;                            // "<archive>/"
            std::map<std::string, std::uint64_t> sizes_;    // entry name -> uncompressed size
        };

        Directory ArchiveChecker::findDirectory() const
        {
            const std::uint64_t n = b_.size();
            if (n == 0)
                fail("", "file is empty (0 bytes); expected a " + what_);
            if (n < END_SIZE)
                fail("", "too short (" + std::to_string(n) + " bytes) to be a " + what_ + " (a LibTorch zip archive)");
            // The end record is the last 22 bytes plus its comment (at most 65535 bytes).
            const std::uint64_t lowest = n - END_SIZE > 0xffff ? n - END_SIZE - 0xffff : 0;
            for (std::uint64_t at = n - END_SIZE;; --at)
            {
                if (le(at, 4) == END_SIG && le(at + 20, 2) == n - END_SIZE - at)
                    return readEnd(at);
                if (at == lowest)
                    break;
            }
            fail("", "not a " + what_ + ": no zip end-of-central-directory record (truncated, or not a LibTorch archive)");
        }

        Directory ArchiveChecker::readEnd(std::uint64_t at) const
        {
            const std::string where = "end of central directory";
            Directory d{le(at + 16, 4), le(at + 12, 4), le(at + 10, 2), at};
            const bool zip64 = at >= LOCATOR_SIZE && le(at - LOCATOR_SIZE, 4) == ZIP64_LOCATOR_SIG;
            if (zip64)
            {
                const Directory classic = d;
                readZip64End(d, at - LOCATOR_SIZE);
                // The classic record repeats the zip64 values or holds the "see zip64" markers.
                if ((classic.count != 0xffff && classic.count != d.count) ||
                    (classic.size != 0xffffffffu && classic.size != d.size) ||
                    (classic.offset != 0xffffffffu && classic.offset != d.offset))
                    fail(where, "disagrees with the zip64 end record");
            }
            else
            {
                if (le(at + 4, 2) != 0 || le(at + 6, 2) != 0 || le(at + 8, 2) != d.count)
                    fail(where, "describes a multi-disk archive (not supported)");
                if (d.count == 0xffff || d.size == 0xffffffffu || d.offset == 0xffffffffu)
                    fail(where, "refers to a zip64 record that is not there (truncated?)");
            }
            if (d.offset > d.end || d.size != d.end - d.offset)
                fail("central directory", "its offset and size do not match the end record (truncated or damaged file)");
            if (d.count == 0)
                fail("central directory", "is empty: the archive holds no entries");
            if (d.count > d.size / CENTRAL_SIZE)
                fail("central directory", "too small for the " + std::to_string(d.count) + " entries it should hold");
            return d;
        }

        void ArchiveChecker::readZip64End(Directory &d, std::uint64_t locator) const
        {
            const std::string where = "zip64 end of central directory";
            if (le(locator + 4, 4) != 0 || le(locator + 16, 4) != 1)
                fail(where, "describes a multi-disk archive (not supported)");
            const std::uint64_t at = le(locator + 8, 8);
            if (at > locator || locator - at < ZIP64_END_SIZE)
                fail(where, "offset in the zip64 locator is out of range");
            if (le(at, 4) != ZIP64_END_SIG)
                fail(where, "signature missing (damaged file)");
            if (le(at + 4, 8) != locator - at - 12)
                fail(where, "record size does not match its position");
            if (le(at + 16, 4) != 0 || le(at + 20, 4) != 0 || le(at + 24, 8) != le(at + 32, 8))
                fail(where, "describes a multi-disk archive (not supported)");
            d = Directory{le(at + 48, 8), le(at + 40, 8), le(at + 32, 8), at};
        }

        Entry ArchiveChecker::readCentralEntry(std::uint64_t &pos, const Directory &d, std::uint64_t index) const
        {
            const std::string where = "central directory entry " + std::to_string(index);
            if (!fits(pos, CENTRAL_SIZE, d.end) || le(pos, 4) != CENTRAL_SIG)
                fail(where, "missing or damaged (central directory truncated or corrupted)");
            Entry e;
            e.flags = std::uint16_t(le(pos + 8, 2));
            e.method = std::uint16_t(le(pos + 10, 2));
            e.crc = std::uint32_t(le(pos + 16, 4));
            e.compSize = le(pos + 20, 4);
            e.size = le(pos + 24, 4);
            e.local = le(pos + 42, 4);
            const std::uint64_t nameLen = le(pos + 28, 2), total = CENTRAL_SIZE + nameLen + le(pos + 30, 2) + le(pos + 32, 2);
            if (!fits(pos, total, d.end))
                fail(where, "runs past the end of the central directory");
            e.name = std::string(b_.substr(pos + CENTRAL_SIZE, nameLen));
            const std::string name = printable(e.name);
            if (e.name.empty())
                fail(where, "has an empty name");
            if (std::any_of(e.name.begin(), e.name.end(), [](char c) { return (unsigned char)c < 0x20 || c == 0x7f; }))
                fail(name, "entry name contains control characters");
            if (e.compSize == 0xffffffffu || e.size == 0xffffffffu || e.local == 0xffffffffu || le(pos + 34, 2) == 0xffff)
                fail(name, "is a zip64 entry (only needed beyond 4 GiB; not supported)");
            if (le(pos + 34, 2) != 0)
                fail(name, "lies on another disk (multi-disk archives are not supported)");
            if (e.flags & (FLAGS_ENCRYPTED | FLAG_MASKED_DIRECTORY))
                fail(name, "is encrypted (LibTorch never encrypts)");
            if (e.method != METHOD_STORED && e.method != METHOD_DEFLATED)
                fail(name, "uses compression method " + std::to_string(e.method) +
                               "; LibTorch writes stored entries (deflated only for code)");
            if (e.method == METHOD_STORED && e.compSize != e.size)
                fail(name, "is stored (uncompressed) but its compressed and uncompressed sizes differ");
            pos += total;
            return e;
        }

        void ArchiveChecker::checkLocal(Entry &e, std::uint64_t limit) const
        {
            const std::string name = printable(e.name);
            if (!fits(e.local, LOCAL_SIZE, limit) || le(e.local, 4) != LOCAL_SIG)
                fail(name, "local header is missing or outside the archive's entry area");
            const std::uint64_t nameLen = le(e.local + 26, 2), extraLen = le(e.local + 28, 2);
            if (le(e.local + 6, 2) != e.flags || le(e.local + 8, 2) != e.method)
                fail(name, "local header disagrees with the central directory (flags or method)");
            if (!fits(e.local + LOCAL_SIZE, nameLen + extraLen, limit) ||
                b_.substr(e.local + LOCAL_SIZE, nameLen) != e.name)
                fail(name, "local header names a different entry (damaged file)");
            // With a data descriptor the header fields may be zero; otherwise they must agree.
            const std::uint64_t local[3] = {le(e.local + 14, 4), le(e.local + 18, 4), le(e.local + 22, 4)};
            const std::uint64_t central[3] = {e.crc, e.compSize, e.size};
            for (int i = 0; i < 3; ++i)
                if (local[i] != central[i] && !((e.flags & FLAG_DESCRIPTOR) && local[i] == 0))
                    fail(name, "local header disagrees with the central directory (CRC or sizes)");
            e.data = e.local + LOCAL_SIZE + nameLen + extraLen;
            if (!fits(e.data, e.compSize, limit))
                fail(name, "data runs past the archive's entry area (truncated or damaged file)");
            e.end = e.data + e.compSize;
            if (e.flags & FLAG_DESCRIPTOR)
                checkDescriptor(e, limit);
        }

        void ArchiveChecker::checkDescriptor(Entry &e, std::uint64_t limit) const
        {
            // A data descriptor: [signature] crc, compressed size, size (32 bits each for non-zip64).
            const auto matches = [&](std::uint64_t at) {
                return fits(at, 12, limit) && le(at, 4) == e.crc && le(at + 4, 4) == e.compSize && le(at + 8, 4) == e.size;
            };
            if (fits(e.end, 4, limit) && le(e.end, 4) == DESCRIPTOR_SIG && matches(e.end + 4))
                e.end += 16;
            else if (matches(e.end))
                e.end += 12;
            else
                fail(printable(e.name), "data descriptor is missing or disagrees with the central directory");
        }

        void ArchiveChecker::checkLayout(const std::vector<Entry> &entries) const
        {
            std::vector<const Entry *> order;
            order.reserve(entries.size());
            for (const auto &e : entries)
                order.push_back(&e);
            std::sort(order.begin(), order.end(), [](const Entry *a, const Entry *b) { return a->local < b->local; });
            for (std::size_t i = 1; i < order.size(); ++i)
                if (order[i]->local < order[i - 1]->end)
                    fail(printable(order[i]->name), "overlaps entry " + printable(order[i - 1]->name) + " (damaged file)");
        }

        void ArchiveChecker::checkNames(const std::vector<Entry> &entries)
        {
            // LibTorch keeps every entry under one folder named after the first entry's.
            const auto slash = entries.front().name.find('/');
            if (slash == std::string::npos || slash == 0)
                fail(printable(entries.front().name), "is not inside an archive folder: not a " + what_);
            prefix_ = entries.front().name.substr(0, slash + 1);
            for (const auto &e : entries)
            {
                if (!startsWith(e.name, prefix_) || e.name.size() == prefix_.size())
                    fail(printable(e.name), "lies outside the archive folder " + printable(prefix_));
                if (!sizes_.emplace(e.name, e.size).second)
                    fail(printable(e.name), "appears twice in the archive");
            }
            for (const char *required : {"data.pkl", "version"})
                if (sizes_.find(prefix_ + required) == sizes_.end())
                    fail(printable(prefix_ + required), "missing: not a " + what_ + " (damaged or foreign archive)");
        }

        std::string_view ArchiveChecker::contents(const Entry &e, std::string &scratch, bool verify) const
        {
            const std::string name = printable(e.name);
            std::string_view data = b_.substr(e.data, e.compSize);
            if (e.method == METHOD_DEFLATED)
            {
                if (!startsWith(e.name, prefix_ + "code/"))
                    fail(name, "is compressed (deflated); LibTorch writes tensor and pickle entries uncompressed");
                if (e.size > MAX_INFLATED_BYTES || e.size > e.compSize * 1032 + 64)
                    fail(name, "declares an implausible uncompressed size (" + std::to_string(e.size) + " bytes)");
                try
                {
                    Inflater(data, e.size, scratch).run();
                }
                catch (const DeflateError &err)
                {
                    fail(name, std::string("compressed data is damaged: ") + err.why);
                }
                data = scratch;
            }
            if (verify && crc32(data) != e.crc)
                fail(name, "CRC-32 mismatch: the entry's data was changed or damaged");
            return data;
        }

        void ArchiveChecker::checkContents(const Entry &e, std::string_view data) const
        {
            const std::string name = printable(e.name);
            const std::string_view rel = std::string_view(e.name).substr(prefix_.size());
            if (rel == "version")
            {
                const auto digits = endsWith(data, "\n") ? data.substr(0, data.size() - 1) : data;
                if (digits.empty() || digits.size() > 8 ||
                    !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
                    fail(name, "is not a format version number");
            }
            else if (rel == "data.pkl")
                PickleScanner(source_, e.name, data, {{prefix_ + "data/"}, &sizes_}).run();
            else if (rel == "constants.pkl")
                PickleScanner(source_, e.name, data, {{prefix_ + "constants/", prefix_ + "data/"}, &sizes_}).run();
            else if (startsWith(rel, "code/") && endsWith(rel, ".debug_pkl"))
                PickleScanner(source_, e.name, data, {{}, &sizes_}).run();
            else if (startsWith(rel, "code/") && endsWith(rel, ".py"))
            {
                const auto bad = firstNonText(data);
                if (bad != std::string_view::npos)
                    fail(name, "TorchScript code is not valid UTF-8 text (byte " + std::to_string(bad) + ")");
            }
        }

        void ArchiveChecker::run()
        {
            const Directory d = findDirectory();
            std::vector<Entry> entries;
            entries.reserve(std::size_t(d.count));  // bounded: count <= directory size / 46
            std::uint64_t pos = d.offset;
            for (std::uint64_t i = 0; i < d.count; ++i)
                entries.push_back(readCentralEntry(pos, d, i));
            if (pos != d.end)
                fail("central directory", "holds more than the " + std::to_string(d.count) + " entries the end record declares");
            for (auto &e : entries)
                checkLocal(e, d.offset);
            checkLayout(entries);
            checkNames(entries);
            std::string scratch;
            for (const auto &e : entries)  // integrity first: a damaged entry is reported as damaged
                contents(e, scratch, true);
            for (const auto &e : entries)
                checkContents(e, contents(e, scratch, false));
        }

        struct FileCloser
        {
            int fd;
            ~FileCloser()
            {
                ::close(fd);
            }
        };

        std::string fileKind(mode_t m)
        {
            if (S_ISDIR(m))
                return "a directory";
            if (S_ISFIFO(m))
                return "a FIFO";
            if (S_ISSOCK(m))
                return "a socket";
            if (S_ISCHR(m) || S_ISBLK(m))
                return "a device";
            return "not a regular file";
        }

        /** Reads a regular file of bounded size; refuses FIFOs, directories and devices before opening. */
        std::string readRegularFile(const std::string &path, const std::string &what)
        {
            struct stat st
            {
            };
            if (::stat(path.c_str(), &st) != 0)
                throw InputError(path, "", "cannot open " + what + ": " + std::strerror(errno));
            if (!S_ISREG(st.st_mode))
                throw InputError(path, "", "is " + fileKind(st.st_mode) + ", not a " + what);
            const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
            if (fd < 0)
                throw InputError(path, "", "cannot open " + what + ": " + std::strerror(errno));
            const FileCloser closer{fd};
            // Check the opened file again: the path may have been replaced in between.
            if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
                throw InputError(path, "", "was replaced by " + fileKind(st.st_mode) + " while being opened");
            if (std::uint64_t(st.st_size) > MAX_TORCH_ARCHIVE_BYTES)
                throw InputError(path, "", "is " + std::to_string(st.st_size) + " bytes, more than the " +
                                               std::to_string(MAX_TORCH_ARCHIVE_BYTES) + " accepted for a " + what);
            std::string bytes(std::size_t(st.st_size), '\0');
            std::size_t got = 0;
            while (got < bytes.size())
            {
                const ssize_t r = ::read(fd, &bytes[got], bytes.size() - got);
                if (r < 0 && errno == EINTR)
                    continue;
                if (r < 0)
                    throw InputError(path, "", "cannot read " + what + ": " + std::strerror(errno));
                if (r == 0)
                    throw InputError(path, "", "shrank while being read");
                got += std::size_t(r);
            }
            return bytes;
        }
    }  // namespace

    std::uint32_t crc32(std::string_view bytes)
    {
        const auto &t = CRC_TABLES;
        std::uint32_t c = 0xffffffffu;
        const auto *p = reinterpret_cast<const unsigned char *>(bytes.data());
        std::size_t n = bytes.size();
        for (; n >= 8; p += 8, n -= 8)
        {
            const std::uint32_t lo = c ^ word(p), hi = word(p + 4);
            c = t[7][lo & 0xffu] ^ t[6][(lo >> 8) & 0xffu] ^ t[5][(lo >> 16) & 0xffu] ^ t[4][lo >> 24] ^
                t[3][hi & 0xffu] ^ t[2][(hi >> 8) & 0xffu] ^ t[1][(hi >> 16) & 0xffu] ^ t[0][hi >> 24];
        }
        for (; n > 0; ++p, --n)
            c = t[0][(c ^ *p) & 0xffu] ^ (c >> 8);
        return c ^ 0xffffffffu;
    }

    void checkTorchArchiveBytes(const std::string &source, std::string_view bytes, const std::string &what)
    {
        if (bytes.size() > MAX_TORCH_ARCHIVE_BYTES)
            throw InputError(source, "", "is larger than the " + std::to_string(MAX_TORCH_ARCHIVE_BYTES) +
                                             " bytes accepted for a " + what);
        ArchiveChecker(source, what, bytes).run();
    }

    std::string readCheckedTorchArchive(const std::string &path, const std::string &what)
    {
        std::string bytes = readRegularFile(path, what);
        checkTorchArchiveBytes(path, bytes, what);
        return bytes;
    }

    void checkTorchArchive(const std::string &path, const std::string &what)
    {
        readCheckedTorchArchive(path, what);
    }
}  // namespace avin::learning
