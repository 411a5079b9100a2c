// libFuzzer target: the ROS map_server YAML loader, avin::grid::loadMapServer.
// The input is the YAML file. Beside it lie a small valid 8-bit PGM (map.pgm), a 16-bit PGM
// (map16.pgm) and a PNG (map.png), so that inputs naming them reach the image stage; the image
// parsers themselves have their own targets (fuzz_pgm, fuzz_png).
#include <cstddef>
#include <cstdint>
#include <string>

#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "fuzz_common.h"

namespace
{
    // 4 x 3 grey, free / occupied / unknown values.
    const std::string PGM8 = std::string("P5\n4 3\n255\n") + std::string("\xfe\x00\xcd\xfe\xfe\xfe\x00\x00\x80\xfe\xfe\x00", 12);
    const std::string PGM16 = std::string("P5\n2 2\n65535\n") + std::string("\xff\xff\x00\x00\x80\x00\xff\xfe", 8);
    // 2 x 2 8-bit grey PNG.
    const unsigned char PNG_BYTES[] = {
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
        0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02,
        0x08, 0x00, 0x00, 0x00, 0x00, 0x57, 0xdd, 0x52, 0xf8, 0x00, 0x00, 0x00,
        0x0e, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x60, 0xf8, 0xcf, 0xf0,
        0xbf, 0x01, 0x00, 0x06, 0x80, 0x02, 0x7f, 0x7a, 0x84, 0x40, 0x13, 0x00,
        0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
    };
    const std::string PNG(reinterpret_cast<const char *>(PNG_BYTES), sizeof PNG_BYTES);

    bool prepare()
    {
        avin_fuzz::writeFile("map.pgm", PGM8);
        avin_fuzz::writeFile("map16.pgm", PGM16);
        avin_fuzz::writeFile("map.png", PNG);
        return true;
    }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    static const bool ready = prepare();
    (void)ready;
    const std::string path = avin_fuzz::writeInput("map.yaml", data, size);
    try
    {
        const avin::grid::OccupancyGrid grid = avin::grid::loadMapServer(path);
        volatile int n = grid.width() + grid.height();
        (void)n;
    }
    catch (const avin::InputError &)
    {
    }
    return 0;
}
