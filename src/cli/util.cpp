#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "commands.h"

namespace avin::cli
{
    bool stderrIsTerminal()
    {
        return isatty(STDERR_FILENO) != 0;
    }

    std::string formatDuration(double s)
    {
        char buf[64];
        if (!std::isfinite(s) || s < 0)
            return "?";
        if (s < 60)
            std::snprintf(buf, sizeof buf, "%.1f s", s);
        else if (s < 3600)
            std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
        else
            std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
        return buf;
    }
}  // namespace avin::cli
