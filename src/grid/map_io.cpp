#include "avin/grid/map_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string_view>
#include <system_error>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/input_file.h"

// stb_image, compiled privately into this file (static functions), PNG only and from memory only:
// we read and size-check files ourselves and keep the decoder's attack surface small.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#define STBI_NO_LINEAR
#define STBI_NO_HDR
#define STBI_MAX_DIMENSIONS (1 << 16)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_image.h>
#pragma GCC diagnostic pop

namespace avin::grid
{
    namespace
    {
        namespace fs = std::filesystem;

        constexpr std::uintmax_t MAX_YAML_BYTES = 1u << 20;
        constexpr std::uintmax_t MAX_IMAGE_BYTES = 1u << 30;
        constexpr std::uintmax_t MAX_TEXT_MAP_BYTES = 1u << 30;
        constexpr std::uintmax_t MAX_SCEN_BYTES = 1u << 29;

        std::string lineWhere(std::size_t line)
        {
            return "line " + std::to_string(line);
        }

        /** A short, printable rendering of untrusted text for error messages. */
        std::string snippet(std::string_view s)
        {
            std::string out = "'";
            const std::size_t n = std::min<std::size_t>(s.size(), 40);
            for (std::size_t i = 0; i < n; ++i)
            {
                const auto c = static_cast<unsigned char>(s[i]);
                if (c >= 0x20 && c < 0x7f)
                    out += static_cast<char>(c);
                else
                {
                    static const char *hex = "0123456789abcdef";
                    out += "\\x";
                    out += hex[c >> 4];
                    out += hex[c & 15];
                }
            }
            if (s.size() > n)
                out += "...";
            return out + "'";
        }

        /** The whole of @p s as a number (int or double); a leading '+' is allowed. */
        template <typename T>
        bool parseNumber(std::string_view s, T &v)
        {
            if (!s.empty() && s.front() == '+')
                s.remove_prefix(1);
            if (s.empty())
                return false;
            // from_chars is locale-independent, unlike strtod and streams.
            const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
            return r.ec == std::errc() && r.ptr == s.data() + s.size();
        }

        std::string formatDouble(double v)
        {
            // Shortest representation that reads back to exactly the same double.
            char buf[64];
            const auto r = std::to_chars(buf, buf + sizeof(buf), v);
            return std::string(buf, r.ptr);
        }

        std::string lower(std::string s)
        {
            for (char &c : s)
                c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            return s;
        }

        void checkSize(const std::string &source, const std::string &where, long long w, long long h,
                       const std::string &what)
        {
            if (w <= 0 || h <= 0)
                throw InputError(source, where,
                                 what + " size " + std::to_string(w) + " x " + std::to_string(h) +
                                     " is invalid: width and height must be at least 1");
            if (w > OccupancyGrid::MAX_SIDE || h > OccupancyGrid::MAX_SIDE)
                throw InputError(source, where,
                                 what + " size " + std::to_string(w) + " x " + std::to_string(h) +
                                     " is oversized: each side must be at most " +
                                     std::to_string(OccupancyGrid::MAX_SIDE));
            if (w * h > MAX_MAP_CELLS)
                throw InputError(source, where,
                                 what + " size " + std::to_string(w) + " x " + std::to_string(h) +
                                     " is oversized: more than " + std::to_string(MAX_MAP_CELLS) + " cells");
        }

        // ------------------------------------------------------------------------------------
        // Pixel -> occupancy

        enum class Mode
        {
            TRINARY,
            SCALE,
            RAW
        };

        struct PixelRule
        {
            Mode mode{Mode::TRINARY};
            double occupiedThresh{0.65};
            double freeThresh{0.196};
            bool negate{false};

            /** Occupied for the mean grey value @p mean of a pixel with maximum value @p maxval. */
            bool occupied(double mean, int maxval) const
            {
                double p;
                if (mode == Mode::RAW)
                {
                    // The value is map_server's occupancy in percent; above 100 means unknown.
                    if (mean > 100.0)
                        return true;
                    p = mean / 100.0;
                }
                else
                    p = negate ? mean / maxval : (maxval - mean) / maxval;
                // p > occupiedThresh is occupied and the band between the thresholds is unknown
                // (trinary) or an intermediate cost (scale): the binary grid keeps both as occupied.
                return !(p < freeThresh);
            }
        };

        void validateRule(const PixelRule &rule, const std::string &source, const std::string &where)
        {
            if (!std::isfinite(rule.occupiedThresh) || rule.occupiedThresh < 0.0 || rule.occupiedThresh > 1.0)
                throw InputError(source, where,
                                 "occupied_thresh " + formatDouble(rule.occupiedThresh) + " must be in [0, 1]");
            if (!std::isfinite(rule.freeThresh) || rule.freeThresh < 0.0 || rule.freeThresh > 1.0)
                throw InputError(source, where, "free_thresh " + formatDouble(rule.freeThresh) + " must be in [0, 1]");
            if (!(rule.freeThresh < rule.occupiedThresh))
                throw InputError(source, where,
                                 "free_thresh " + formatDouble(rule.freeThresh) + " must be less than occupied_thresh " +
                                     formatDouble(rule.occupiedThresh));
        }

        void validateFrame(double resolution, double originX, double originY, const std::string &source,
                           const std::string &where)
        {
            if (!std::isfinite(resolution) || resolution <= 0.0)
                throw InputError(source, where,
                                 "resolution " + formatDouble(resolution) + " must be a finite number > 0");
            if (!std::isfinite(originX) || !std::isfinite(originY))
                throw InputError(source, where,
                                 "origin (" + formatDouble(originX) + ", " + formatDouble(originY) + ") must be finite");
        }

        /** Occupancy of every channel sum 0 .. channels * maxval (pixels are looked up, not recomputed). */
        std::vector<std::uint8_t> occupancyTable(const PixelRule &rule, int channels, int maxval)
        {
            std::vector<std::uint8_t> lut(static_cast<std::size_t>(channels) * static_cast<std::size_t>(maxval) + 1);
            for (std::size_t s = 0; s < lut.size(); ++s)
                lut[s] = rule.occupied(static_cast<double>(s) / channels, maxval) ? OccupancyGrid::OCCUPIED
                                                                                  : OccupancyGrid::FREE;
            return lut;
        }

        // ------------------------------------------------------------------------------------
        // PGM (P5 binary, P2 ASCII)

        class PgmParser
        {
        public:
            PgmParser(const std::string &bytes, const std::string &source) : b_(bytes), source_(source)
            {
            }

            OccupancyGrid parse(const PixelRule &rule, double resolution, double originX, double originY)
            {
                const bool ascii = b_[1] == '2';
                pos_ = 2;
                if (pos_ >= b_.size() || !(isSpace(b_[pos_]) || b_[pos_] == '#'))
                    throw InputError(source_, where(), "PGM header: expected whitespace after the magic number");
                const long long w = headerNumber("width");
                const long long h = headerNumber("height");
                checkSize(source_, where(), w, h, "PGM");
                const long long maxval = headerNumber("maxval");
                if (maxval < 1 || maxval > 65535)
                    throw InputError(source_, where(),
                                     "PGM maxval " + std::to_string(maxval) + " must be in 1..65535");
                const int width = static_cast<int>(w);
                const int height = static_cast<int>(h);
                const int mv = static_cast<int>(maxval);

                // Exactly one whitespace character separates the header from the raster.
                if (pos_ >= b_.size())
                    throw InputError(source_, where(), "PGM truncated: no pixel data after the header");
                if (!isSpace(b_[pos_]))
                    throw InputError(source_, where(), "PGM header: expected whitespace after maxval, found " +
                                                           snippet(std::string_view(b_).substr(pos_, 8)));
                if (b_[pos_] == '\n')
                    ++line_;
                ++pos_;

                // Before the grid is allocated: a 20-byte header must not cost 256 MiB.
                const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
                const std::size_t leastBytes = ascii ? 2 * pixels - 1 : pixels * (mv < 256 ? 1 : 2);
                if (b_.size() - pos_ < leastBytes)
                    throw InputError(source_, "pixel data",
                                     "PGM truncated pixel data: " + std::to_string(width) + " x " + std::to_string(height) +
                                         " pixels need at least " + std::to_string(leastBytes) + " bytes, found " +
                                         std::to_string(b_.size() - pos_));
                OccupancyGrid grid(width, height, resolution, originX, originY, OccupancyGrid::FREE);
                const std::vector<std::uint8_t> lut = occupancyTable(rule, 1, mv);
                std::vector<std::uint8_t> &cells = grid.data();
                if (ascii)
                    readAscii(cells, lut, width, height, mv);
                else
                    readBinary(cells, lut, width, height, mv);
                return grid;
            }

        private:
            static bool isSpace(char c)
            {
                return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
            }

            std::string where() const
            {
                return lineWhere(line_);
            }

            void skipSpaceAndComments()
            {
                while (pos_ < b_.size())
                {
                    const char c = b_[pos_];
                    if (c == '#')
                    {
                        while (pos_ < b_.size() && b_[pos_] != '\n')
                            ++pos_;
                    }
                    else if (isSpace(c))
                    {
                        if (c == '\n')
                            ++line_;
                        ++pos_;
                    }
                    else
                        return;
                }
            }

            /** A non-negative decimal integer; values above 2^40 saturate (they are rejected later). */
            long long readNumber(const char *what, bool header)
            {
                skipSpaceAndComments();
                if (pos_ >= b_.size())
                    throw InputError(source_, where(),
                                     std::string(header ? "PGM header truncated: missing " : "PGM truncated: missing ") +
                                         what);
                if (!std::isdigit(static_cast<unsigned char>(b_[pos_])))
                    throw InputError(source_, where(),
                                     std::string("PGM ") + what + ": expected a non-negative integer, found " +
                                         snippet(std::string_view(b_).substr(pos_, 12)));
                long long v = 0;
                while (pos_ < b_.size() && std::isdigit(static_cast<unsigned char>(b_[pos_])))
                {
                    v = std::min<long long>(v * 10 + (b_[pos_] - '0'), 1LL << 40);
                    ++pos_;
                }
                return v;
            }

            long long headerNumber(const char *what)
            {
                return readNumber(what, true);
            }

            void badValue(long long v, int maxval, int col, int row, const std::string &where)
            {
                throw InputError(source_, where,
                                 "PGM pixel (column " + std::to_string(col) + ", row " + std::to_string(row) +
                                     ") has value " + std::to_string(v) + " above maxval " + std::to_string(maxval));
            }

            void readBinary(std::vector<std::uint8_t> &cells, const std::vector<std::uint8_t> &lut, int width,
                            int height, int maxval)
            {
                const std::size_t bps = maxval < 256 ? 1 : 2;
                const std::size_t need = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * bps;
                const std::size_t have = b_.size() - pos_;
                if (have < need)
                    throw InputError(source_, "pixel data",
                                     "PGM truncated pixel data: expected " + std::to_string(need) + " bytes for " +
                                         std::to_string(width) + " x " + std::to_string(height) + " pixels, found " +
                                         std::to_string(have));
                const auto *p = reinterpret_cast<const unsigned char *>(b_.data() + pos_);
                for (int row = 0; row < height; ++row)
                {
                    // Image row 0 is the top of the map.
                    std::uint8_t *out = cells.data() + static_cast<std::size_t>(height - 1 - row) * width;
                    for (int col = 0; col < width; ++col)
                    {
                        unsigned v = *p++;
                        if (bps == 2)
                            v = (v << 8) | *p++;  // 16-bit PGM samples are big-endian
                        if (v > static_cast<unsigned>(maxval))
                            badValue(v, maxval, col, row, "pixel data");
                        out[col] = lut[v];
                    }
                }
            }

            void readAscii(std::vector<std::uint8_t> &cells, const std::vector<std::uint8_t> &lut, int width,
                           int height, int maxval)
            {
                for (int row = 0; row < height; ++row)
                {
                    std::uint8_t *out = cells.data() + static_cast<std::size_t>(height - 1 - row) * width;
                    for (int col = 0; col < width; ++col)
                    {
                        skipSpaceAndComments();
                        if (pos_ >= b_.size())
                            throw InputError(source_, where(),
                                             "PGM truncated pixel data: found " +
                                                 std::to_string(static_cast<long long>(row) * width + col) + " of " +
                                                 std::to_string(static_cast<long long>(width) * height) +
                                                 " pixel values");
                        const long long v = readNumber("pixel value", false);
                        if (v > maxval)
                            badValue(v, maxval, col, row, where());
                        out[col] = lut[static_cast<std::size_t>(v)];
                    }
                }
            }

            const std::string &b_;
            const std::string &source_;
            std::size_t pos_{0};
            std::size_t line_{1};
        };

        // ------------------------------------------------------------------------------------
        // PNG via stb_image

        template <typename T>
        void fillFromSamples(std::vector<std::uint8_t> &cells, const T *samples, int width, int height, int channels,
                             const std::vector<std::uint8_t> &lut)
        {
            for (int row = 0; row < height; ++row)
            {
                std::uint8_t *out = cells.data() + static_cast<std::size_t>(height - 1 - row) * width;
                const T *in = samples + static_cast<std::size_t>(row) * width * channels;
                for (int col = 0; col < width; ++col, in += channels)
                {
                    std::size_t sum = 0;
                    for (int c = 0; c < channels; ++c)
                        sum += in[c];
                    out[col] = lut[sum];
                }
            }
        }

        /** stb's reason for its last failure; stb may return NULL (e.g. a zlib stream with block type 3). */
        std::string stbReason()
        {
            const char *reason = stbi_failure_reason();
            return reason ? printableText(reason) : std::string("corrupt image data");
        }

        std::uint32_t bigEndian32(const std::string &b, std::size_t at)
        {
            return (std::uint32_t(static_cast<unsigned char>(b[at])) << 24) |
                   (std::uint32_t(static_cast<unsigned char>(b[at + 1])) << 16) |
                   (std::uint32_t(static_cast<unsigned char>(b[at + 2])) << 8) | static_cast<unsigned char>(b[at + 3]);
        }

        /** The PNG with its chunk list checked before stb sees it: every chunk lies inside the file
         *  (stb would otherwise grow its buffer to a declared 2 GiB IDAT first), empty IDAT chunks are
         *  dropped (stb copies 0 bytes to a NULL buffer), and the decoded size is at most what the
         *  compressed data can hold (deflate expands at most ~1032x), below 2^31 (stb's int sizes).
         *  Returns the bytes to decode. */
        std::string checkedPngChunks(const std::string &bytes, const std::string &source)
        {
            std::string out = bytes.substr(0, 8);
            std::uint64_t idatBytes = 0, rawBytes = 0;
            std::size_t at = 8;
            while (at + 12 <= bytes.size())
            {
                const std::uint32_t length = bigEndian32(bytes, at);
                if (length > bytes.size() - at - 12)
                    throw InputError(source, "PNG chunk at byte " + std::to_string(at),
                                     "declares " + std::to_string(length) + " bytes, more than the file holds");
                const std::string type = bytes.substr(at + 4, 4);
                if (type == "IHDR" && length >= 13)
                {
                    const std::uint64_t w = bigEndian32(bytes, at + 8), h = bigEndian32(bytes, at + 12);
                    const unsigned depth = static_cast<unsigned char>(bytes[at + 16]);
                    const unsigned colour = static_cast<unsigned char>(bytes[at + 17]);
                    const unsigned samples = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
                    rawBytes = h * (1 + (w * samples * depth + 7) / 8);
                }
                if (type == "IDAT")
                    idatBytes += length;
                if (type != "IDAT" || length > 0)
                    out.append(bytes, at, 12 + static_cast<std::size_t>(length));
                at += 12 + static_cast<std::size_t>(length);
                if (type == "IEND")
                    break;
            }
            if (rawBytes >= (std::uint64_t(1) << 31) || rawBytes > 1032 * idatBytes + 1024)
                throw InputError(source, "PNG data",
                                 "the header's " + std::to_string(rawBytes) + " bytes of pixels cannot come from " +
                                     std::to_string(idatBytes) + " bytes of compressed data");
            return out;
        }

        OccupancyGrid parsePng(const std::string &fileBytes, const std::string &source, const PixelRule &rule,
                               double resolution, double originX, double originY)
        {
            const std::string bytes = checkedPngChunks(fileBytes, source);
            const auto *data = reinterpret_cast<const stbi_uc *>(bytes.data());
            const int len = static_cast<int>(bytes.size());
            int w = 0, h = 0, comp = 0;
            if (!stbi_info_from_memory(data, len, &w, &h, &comp))
                throw InputError(source, "PNG header",
                                 "cannot read the PNG: " + stbReason());
            checkSize(source, "PNG header", w, h, "PNG");
            // Grey (+alpha) keeps the grey channel, RGB(A) keeps the colour channels: alpha is ignored.
            const int channels = comp <= 2 ? 1 : 3;
            const bool sixteen = stbi_is_16_bit_from_memory(data, len) != 0;
            const int maxval = sixteen ? 65535 : 255;
            int w2 = 0, h2 = 0, comp2 = 0;
            void *pixels = sixteen ? static_cast<void *>(stbi_load_16_from_memory(data, len, &w2, &h2, &comp2, channels))
                                   : static_cast<void *>(stbi_load_from_memory(data, len, &w2, &h2, &comp2, channels));
            if (!pixels)
                throw InputError(source, "PNG data", "cannot decode the PNG: " + stbReason());
            if (w2 != w || h2 != h)
            {
                stbi_image_free(pixels);
                throw InputError(source, "PNG data", "decoded size differs from the header");
            }
            OccupancyGrid grid(w, h, resolution, originX, originY, OccupancyGrid::FREE);
            const std::vector<std::uint8_t> lut = occupancyTable(rule, channels, maxval);
            if (sixteen)
                fillFromSamples(grid.data(), static_cast<const std::uint16_t *>(pixels), w, h, channels, lut);
            else
                fillFromSamples(grid.data(), static_cast<const stbi_uc *>(pixels), w, h, channels, lut);
            stbi_image_free(pixels);
            return grid;
        }

        OccupancyGrid loadImage(const std::string &path, const PixelRule &rule, double resolution, double originX,
                                double originY)
        {
            const std::string bytes = readInputFile(path, "map image", MAX_IMAGE_BYTES);
            if (bytes.empty())
                throw InputError(path, "", "empty file (expected a PGM or PNG image)");
            static const char pngMagic[] = "\x89PNG\r\n\x1a\n";
            if (bytes.size() >= 8 && std::memcmp(bytes.data(), pngMagic, 8) == 0)
                return parsePng(bytes, path, rule, resolution, originX, originY);
            if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2'))
                return PgmParser(bytes, path).parse(rule, resolution, originX, originY);
            if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] >= '1' && bytes[1] <= '7')
                throw InputError(path, "line 1",
                                 std::string("unsupported Netpbm format P") + bytes[1] +
                                     " (bad magic: only P5 and P2 greyscale PGM are supported)");
            throw InputError(path, "",
                             "unrecognised image format (bad magic: expected a PGM 'P5'/'P2' or a PNG)");
        }

        // ------------------------------------------------------------------------------------
        // map_server YAML

        std::string markWhere(const YAML::Node &node)
        {
            const YAML::Mark m = node.Mark();
            return m.line >= 0 ? lineWhere(static_cast<std::size_t>(m.line) + 1) : std::string();
        }

        double yamlNumber(const YAML::Node &node, const std::string &key, const std::string &source)
        {
            // YAML spells NaN and infinity .nan / .inf: recognised, so the message says what is wrong.
            if (node.IsScalar())
            {
                const std::string s = lower(node.Scalar());
                if (s == ".nan" || s == ".inf" || s == "+.inf" || s == "-.inf")
                    throw InputError(source, markWhere(node),
                                     key + ": expected a finite number, found " + snippet(node.Scalar()));
            }
            double v = 0.0;
            if (!node.IsScalar() || !parseNumber(node.Scalar(), v))
                throw InputError(source, markWhere(node),
                                 key + ": expected a number" +
                                     (node.IsScalar() ? ", found " + snippet(node.Scalar()) : std::string()));
            if (!std::isfinite(v))
                throw InputError(source, markWhere(node), key + ": expected a finite number, found " + snippet(node.Scalar()));
            return v;
        }

        InputError yamlError(const std::string &source, const YAML::Exception &e)
        {
            const std::string where = e.mark.line >= 0 ? lineWhere(static_cast<std::size_t>(e.mark.line) + 1) : "";
            if (dynamic_cast<const YAML::DeepRecursion *>(&e))
                return InputError(source, where, "invalid YAML: nesting too deep");
            // The parser's message may quote raw bytes of the input.
            return InputError(source, where, "invalid YAML: " + printableText(e.msg));
        }

        std::string dirOf(const std::string &path)
        {
            const std::size_t slash = path.find_last_of('/');
            return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
        }

        std::string baseOf(const std::string &path)
        {
            const std::size_t slash = path.find_last_of('/');
            return slash == std::string::npos ? path : path.substr(slash + 1);
        }

        /** Extension of the file name, lower case, with the dot ("" if none). */
        std::string extensionOf(const std::string &path)
        {
            const std::string base = baseOf(path);
            const std::size_t dot = base.find_last_of('.');
            return dot == std::string::npos || dot == 0 ? std::string() : lower(base.substr(dot));
        }

        /** A YAML scalar for @p s: plain when safe, single-quoted otherwise. */
        std::string yamlString(const std::string &s)
        {
            const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
                return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '/';
            });
            if (plain)
                return s;
            std::string out = "'";
            for (char c : s)
            {
                out += c;
                if (c == '\'')
                    out += '\'';
            }
            return out + "'";
        }

        // ------------------------------------------------------------------------------------
        // Text files split into lines

        class LineReader
        {
        public:
            explicit LineReader(const std::string &text) : t_(text)
            {
            }
            /** Next line without its '\n' or "\r\n"; false at the end. */
            bool next(std::string_view &line)
            {
                if (pos_ >= t_.size())
                    return false;
                const std::size_t nl = t_.find('\n', pos_);
                const std::size_t end = nl == std::string::npos ? t_.size() : nl;
                line = std::string_view(t_).substr(pos_, end - pos_);
                if (!line.empty() && line.back() == '\r')
                    line.remove_suffix(1);
                pos_ = nl == std::string::npos ? t_.size() : nl + 1;
                ++number_;
                return true;
            }
            std::size_t number() const
            {
                return number_;
            }
            /** Bytes after the current line. */
            std::size_t remaining() const
            {
                return t_.size() - pos_;
            }

        private:
            const std::string &t_;
            std::size_t pos_{0};
            std::size_t number_{0};
        };

        std::vector<std::string_view> splitFields(std::string_view line)
        {
            std::vector<std::string_view> out;
            std::size_t i = 0;
            while (i < line.size())
            {
                while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
                    ++i;
                const std::size_t start = i;
                while (i < line.size() && line[i] != ' ' && line[i] != '\t')
                    ++i;
                if (i > start)
                    out.push_back(line.substr(start, i - start));
            }
            return out;
        }

        bool blank(std::string_view line)
        {
            return std::all_of(line.begin(), line.end(), [](char c) { return c == ' ' || c == '\t'; });
        }

        void validateEntry(const ScenarioEntry &e, const std::string &source, const std::string &where)
        {
            if (e.bucket < 0)
                throw InputError(source, where, "bucket " + std::to_string(e.bucket) + " must not be negative");
            if (e.map.empty() || std::any_of(e.map.begin(), e.map.end(), [](char c) {
                    return std::isspace(static_cast<unsigned char>(c)) || c == '\0';
                }))
                throw InputError(source, where, "map name " + snippet(e.map) + " must be non-empty without whitespace");
            if (e.mapWidth <= 0 || e.mapHeight <= 0 || e.mapWidth > OccupancyGrid::MAX_SIDE ||
                e.mapHeight > OccupancyGrid::MAX_SIDE)
                throw InputError(source, where,
                                 "map size " + std::to_string(e.mapWidth) + " x " + std::to_string(e.mapHeight) +
                                     " must be positive and at most " + std::to_string(OccupancyGrid::MAX_SIDE) +
                                     " per side (negative or zero size)");
            auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < e.mapWidth && y < e.mapHeight; };
            if (!inside(e.startX, e.startY))
                throw InputError(source, where,
                                 "start (" + std::to_string(e.startX) + ", " + std::to_string(e.startY) +
                                     ") is outside the " + std::to_string(e.mapWidth) + " x " +
                                     std::to_string(e.mapHeight) + " map (negative or too large)");
            if (!inside(e.goalX, e.goalY))
                throw InputError(source, where,
                                 "goal (" + std::to_string(e.goalX) + ", " + std::to_string(e.goalY) +
                                     ") is outside the " + std::to_string(e.mapWidth) + " x " +
                                     std::to_string(e.mapHeight) + " map (negative or too large)");
            if (!std::isfinite(e.optimalLength) || e.optimalLength < 0.0)
                throw InputError(source, where,
                                 "optimal length " + formatDouble(e.optimalLength) +
                                     " must be a finite number >= 0 (NaN, infinite or negative)");
        }
    }  // namespace

    // ----------------------------------------------------------------------------------------

    OccupancyGrid loadImageMap(const std::string &imagePath, double resolution, double originX, double originY,
                               double occupiedThresh, double freeThresh, bool negate)
    {
        PixelRule rule;
        rule.occupiedThresh = occupiedThresh;
        rule.freeThresh = freeThresh;
        rule.negate = negate;
        validateRule(rule, imagePath, "");
        validateFrame(resolution, originX, originY, imagePath, "");
        return loadImage(imagePath, rule, resolution, originX, originY);
    }

    OccupancyGrid loadMapServer(const std::string &yamlPath)
    {
        const std::string text = readInputFile(yamlPath, "map YAML file", MAX_YAML_BYTES);
        if (std::all_of(text.begin(), text.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }))
            throw InputError(yamlPath, "", "empty file (expected map_server keys image, resolution, origin, ...)");
        YAML::Node root;
        try
        {
            root = YAML::Load(text);
        }
        catch (const YAML::Exception &e)
        {
            throw yamlError(yamlPath, e);
        }
        if (!root.IsMap())
            throw InputError(yamlPath, "",
                             "expected a YAML mapping with the map_server keys image, resolution, origin, "
                             "occupied_thresh, free_thresh");

        static const std::set<std::string> known = {"image",           "resolution",  "origin", "negate",
                                                    "occupied_thresh", "free_thresh", "mode"};
        std::set<std::string> seen;
        try
        {
            for (const auto &kv : root)
            {
                if (!kv.first.IsScalar())
                    throw InputError(yamlPath, markWhere(kv.first), "keys must be plain names");
                const std::string key = kv.first.Scalar();
                if (!known.count(key))
                    throw InputError(yamlPath, markWhere(kv.first),
                                     "unknown key " + quotedName(key) +
                                         " (known: image, resolution, origin, negate, occupied_thresh, free_thresh, "
                                         "mode)");
                if (!seen.insert(key).second)
                    throw InputError(yamlPath, markWhere(kv.first), "duplicate key " + quotedName(key));
            }
            for (const char *key : {"image", "resolution", "origin", "occupied_thresh", "free_thresh"})
                if (!seen.count(key))
                    throw InputError(yamlPath, "", std::string("missing required key '") + key + "'");

            const YAML::Node imageNode = root["image"];
            if (!imageNode.IsScalar() || imageNode.Scalar().empty())
                throw InputError(yamlPath, markWhere(imageNode), "image: expected a file name");
            const std::string image = imageNode.Scalar();

            const YAML::Node resNode = root["resolution"];
            const double resolution = yamlNumber(resNode, "resolution", yamlPath);
            if (resolution <= 0.0)
                throw InputError(yamlPath, markWhere(resNode),
                                 "resolution: must be > 0, found " + snippet(resNode.Scalar()));

            const YAML::Node originNode = root["origin"];
            if (!originNode.IsSequence() || originNode.size() != 3)
                throw InputError(yamlPath, markWhere(originNode), "origin: expected [x, y, yaw]");
            const double ox = yamlNumber(originNode[0], "origin x", yamlPath);
            const double oy = yamlNumber(originNode[1], "origin y", yamlPath);
            const double yaw = yamlNumber(originNode[2], "origin yaw", yamlPath);
            // A rotated map cannot be expressed by an axis-aligned grid; silently ignoring the yaw
            // would put every obstacle in the wrong place.
            if (std::abs(yaw) > 1e-9)
                throw InputError(yamlPath, markWhere(originNode[2]),
                                 "origin yaw " + formatDouble(yaw) +
                                     " is not supported (only axis-aligned maps, yaw = 0; rotate the image instead)");

            PixelRule rule;
            rule.occupiedThresh = yamlNumber(root["occupied_thresh"], "occupied_thresh", yamlPath);
            rule.freeThresh = yamlNumber(root["free_thresh"], "free_thresh", yamlPath);
            validateRule(rule, yamlPath, "");

            if (seen.count("negate"))
            {
                const YAML::Node n = root["negate"];
                const std::string v = n.IsScalar() ? lower(n.Scalar()) : std::string("?");
                if (v == "0" || v == "false")
                    rule.negate = false;
                else if (v == "1" || v == "true")
                    rule.negate = true;
                else
                    throw InputError(yamlPath, markWhere(n),
                                     "negate: expected 0, 1, true or false" +
                                         (n.IsScalar() ? ", found " + snippet(n.Scalar()) : std::string()));
            }
            if (seen.count("mode"))
            {
                const YAML::Node n = root["mode"];
                const std::string v = n.IsScalar() ? n.Scalar() : std::string("?");
                if (v == "trinary")
                    rule.mode = Mode::TRINARY;
                else if (v == "scale")
                    rule.mode = Mode::SCALE;
                else if (v == "raw")
                    rule.mode = Mode::RAW;
                else
                    throw InputError(yamlPath, markWhere(n),
                                     "unknown mode " + (n.IsScalar() ? snippet(n.Scalar()) : std::string("(not a name)")) +
                                         " (expected trinary, scale or raw)");
            }

            const std::string imagePath = !image.empty() && image[0] == '/' ? image : dirOf(yamlPath) + image;
            std::error_code ec;
            if (!std::filesystem::exists(imagePath, ec))
                throw InputError(yamlPath, markWhere(imageNode), "image: file '" + imagePath + "' not found");
            try
            {
                return loadImage(imagePath, rule, resolution, ox, oy);
            }
            catch (const InputError &e)
            {
                // Name both files: the YAML the user passed and the image that is broken.
                throw InputError(yamlPath, markWhere(imageNode), std::string("image: ") + e.what());
            }
        }
        catch (const YAML::Exception &e)
        {
            throw yamlError(yamlPath, e);
        }
    }

    void saveMapServer(const OccupancyGrid &grid, const std::string &yamlPath)
    {
        if (grid.width() <= 0 || grid.height() <= 0)
            throw InputError(yamlPath, "", "cannot save an empty grid");
        const std::string ext = extensionOf(yamlPath);
        if (ext == ".pgm")
            throw InputError(yamlPath, "", "the YAML path must not end in .pgm (the image is written next to it)");
        const std::string base = baseOf(yamlPath);
        const std::string imageName = (ext.empty() ? base : base.substr(0, base.size() - ext.size())) + ".pgm";
        const std::string imagePath = dirOf(yamlPath) + imageName;

        const int w = grid.width();
        const int h = grid.height();
        std::string pgm = "P5\n# AVIN-OMPL occupancy grid: 254 free, 0 occupied\n" + std::to_string(w) + " " +
                          std::to_string(h) + "\n255\n";
        const std::size_t header = pgm.size();
        pgm.resize(header + static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
        for (int row = 0; row < h; ++row)
        {
            const int iy = h - 1 - row;  // image row 0 is the top of the map
            for (int ix = 0; ix < w; ++ix)
                pgm[header + static_cast<std::size_t>(row) * w + ix] =
                    static_cast<char>(grid.occupied(ix, iy) ? 0 : 254);
        }

        std::string yaml;
        yaml += "image: " + yamlString(imageName) + "\n";
        yaml += "mode: trinary\n";
        yaml += "resolution: " + formatDouble(grid.resolution()) + "\n";
        yaml += "origin: [" + formatDouble(grid.originX()) + ", " + formatDouble(grid.originY()) + ", 0]\n";
        yaml += "negate: 0\n";
        yaml += "occupied_thresh: 0.65\n";
        yaml += "free_thresh: 0.196\n";

        // Image first: a YAML file never points at an image that is not there yet.
        writeFileAtomic(imagePath, pgm);
        writeFileAtomic(yamlPath, yaml);
    }

    // ----------------------------------------------------------------------------------------
    // MovingAI

    OccupancyGrid loadMovingAIMap(const std::string &path)
    {
        const std::string text = readInputFile(path, "MovingAI map", MAX_TEXT_MAP_BYTES);
        if (text.empty())
            throw InputError(path, "", "empty file (expected a MovingAI map starting with 'type octile')");
        LineReader lines(text);
        std::string_view line;
        long long width = -1, height = -1;
        bool haveType = false, haveMap = false;
        while (!haveMap && lines.next(line))
        {
            const std::string where = lineWhere(lines.number());
            if (blank(line))
                continue;
            const std::vector<std::string_view> f = splitFields(line);
            const std::string key = lower(std::string(f[0]));
            if (key == "map" && f.size() == 1)
                haveMap = true;
            else if (key == "type" && f.size() == 2)
            {
                if (f[1] != "octile")
                    throw InputError(path, where, "unsupported map type " + snippet(f[1]) + " (expected 'octile')");
                haveType = true;
            }
            else if ((key == "height" || key == "width") && f.size() == 2)
            {
                int v = 0;
                if (!parseNumber(f[1], v))
                    throw InputError(path, where, key + ": expected an integer, found " + snippet(f[1]));
                if (v <= 0)
                    throw InputError(path, where, key + " " + std::to_string(v) + " must be at least 1");
                long long &dst = key == "height" ? height : width;
                if (dst >= 0)
                    throw InputError(path, where, "duplicate '" + key + "' line");
                dst = v;
            }
            else
            {
                // Before 'type octile' the file may be anything (a secret, a binary): quote none of it.
                const std::string quoted = haveType ? " " + snippet(line) : std::string();
                throw InputError(path, where,
                                 "unexpected header line" + quoted +
                                     " (expected 'type octile', 'height H', 'width W' or 'map')");
            }
        }
        if (!haveType)
            throw InputError(path, "", "missing 'type octile' header line");
        if (height < 0)
            throw InputError(path, "", "missing 'height' header line");
        if (width < 0)
            throw InputError(path, "", "missing 'width' header line");
        if (!haveMap)
            throw InputError(path, "", "missing 'map' line before the map rows");
        checkSize(path, lineWhere(lines.number()), width, height, "MovingAI map");

        const int w = static_cast<int>(width);
        const int h = static_cast<int>(height);
        // Before the grid is allocated: a 40-byte header must not cost 256 MiB.
        const std::size_t leastBytes = static_cast<std::size_t>(w) * h + static_cast<std::size_t>(h) - 1;
        if (lines.remaining() < leastBytes)
            throw InputError(path, lineWhere(lines.number()),
                             "truncated map: " + std::to_string(h) + " rows of " + std::to_string(w) +
                                 " cells need at least " + std::to_string(leastBytes) + " bytes, found " +
                                 std::to_string(lines.remaining()));
        OccupancyGrid grid(w, h, 1.0, 0.0, 0.0, OccupancyGrid::FREE);
        std::vector<std::uint8_t> &cells = grid.data();
        for (int y = 0; y < h; ++y)
        {
            if (!lines.next(line))
                throw InputError(path, lineWhere(lines.number()),
                                 "truncated map: expected " + std::to_string(h) + " rows, found " + std::to_string(y));
            const std::string where = lineWhere(lines.number());
            if (line.size() != static_cast<std::size_t>(w))
                throw InputError(path, where,
                                 "map row " + std::to_string(y) + " has " + std::to_string(line.size()) +
                                     " characters, expected " + std::to_string(w));
            std::uint8_t *out = cells.data() + static_cast<std::size_t>(h - 1 - y) * w;  // MovingAI y counts from the top
            for (int x = 0; x < w; ++x)
            {
                const char c = line[x];
                if (c == '.' || c == 'G' || c == 'S')
                    out[x] = OccupancyGrid::FREE;
                else if (c == '@' || c == 'O' || c == 'T' || c == 'W')
                    out[x] = OccupancyGrid::OCCUPIED;
                else
                    throw InputError(path, where + ", column " + std::to_string(x + 1),
                                     "bad map character " + snippet(std::string_view(&line[x], 1)) +
                                         " (passable: . G S; blocked: @ O T W)");
            }
        }
        while (lines.next(line))
            if (!blank(line))
                throw InputError(path, lineWhere(lines.number()),
                                 "unexpected data after the " + std::to_string(h) + " map rows");
        return grid;
    }

    void saveMovingAIMap(const OccupancyGrid &grid, const std::string &path)
    {
        if (grid.width() <= 0 || grid.height() <= 0)
            throw InputError(path, "", "cannot save an empty grid");
        const int w = grid.width();
        const int h = grid.height();
        std::string out = "type octile\nheight " + std::to_string(h) + "\nwidth " + std::to_string(w) + "\nmap\n";
        out.reserve(out.size() + static_cast<std::size_t>(w + 1) * static_cast<std::size_t>(h));
        for (int iy = h - 1; iy >= 0; --iy)
        {
            for (int ix = 0; ix < w; ++ix)
                out += grid.occupied(ix, iy) ? '@' : '.';
            out += '\n';
        }
        writeFileAtomic(path, out);
    }

    std::vector<ScenarioEntry> loadMovingAIScen(const std::string &path)
    {
        const std::string text = readInputFile(path, "MovingAI scenario file", MAX_SCEN_BYTES);
        LineReader lines(text);
        std::string_view line;
        if (!lines.next(line))
            throw InputError(path, "", "empty file (expected 'version 1')");
        {
            const std::vector<std::string_view> f = splitFields(line);
            if (f.size() != 2 || f[0] != "version" || (f[1] != "1" && f[1] != "1.0"))
                throw InputError(path, "line 1", "expected 'version 1' or 'version 1.0' (not a MovingAI scenario file)");
        }
        static const char *names[9] = {"bucket", "map",    "map width", "map height",    "start x",
                                       "start y", "goal x", "goal y",    "optimal length"};
        std::vector<ScenarioEntry> entries;
        while (lines.next(line))
        {
            if (blank(line))
                continue;
            const std::string where = lineWhere(lines.number());
            const std::vector<std::string_view> f = splitFields(line);
            if (f.size() != 9)
                throw InputError(path, where,
                                 "expected 9 fields (bucket map width height startX startY goalX goalY "
                                 "optimalLength), found " +
                                     std::to_string(f.size()));
            ScenarioEntry e;
            int *ints[8] = {&e.bucket, nullptr, &e.mapWidth, &e.mapHeight, &e.startX, &e.startY, &e.goalX, &e.goalY};
            for (int i = 0; i < 8; ++i)
                if (ints[i] && !parseNumber(f[i], *ints[i]))
                    throw InputError(path, where,
                                     std::string(names[i]) + ": expected an integer, found " + snippet(f[i]));
            e.map = std::string(f[1]);
            if (!parseNumber(f[8], e.optimalLength))
                throw InputError(path, where, std::string(names[8]) + ": expected a number, found " + snippet(f[8]));
            validateEntry(e, path, where);
            entries.push_back(std::move(e));
        }
        return entries;
    }

    void saveMovingAIScen(const std::vector<ScenarioEntry> &entries, const std::string &path)
    {
        std::string out = "version 1\n";
        for (std::size_t i = 0; i < entries.size(); ++i)
        {
            const ScenarioEntry &e = entries[i];
            validateEntry(e, path, "entry " + std::to_string(i));
            out += std::to_string(e.bucket) + "\t" + e.map + "\t" + std::to_string(e.mapWidth) + "\t" +
                   std::to_string(e.mapHeight) + "\t" + std::to_string(e.startX) + "\t" + std::to_string(e.startY) +
                   "\t" + std::to_string(e.goalX) + "\t" + std::to_string(e.goalY) + "\t" +
                   formatDouble(e.optimalLength) + "\n";
        }
        writeFileAtomic(path, out);
    }

    OccupancyGrid loadAnyMap(const std::string &path)
    {
        const std::string ext = extensionOf(path);
        if (ext == ".yaml" || ext == ".yml")
            return loadMapServer(path);
        if (ext == ".map")
            return loadMovingAIMap(path);
        if (ext == ".pgm" || ext == ".png")
            return loadImageMap(path, 1.0, 0.0, 0.0);
        throw InputError(path, "",
                         "unknown map file extension " + snippet(ext.empty() ? std::string("(none)") : ext) +
                             " (expected .yaml, .yml, .map, .pgm or .png)");
    }
}  // namespace avin::grid
