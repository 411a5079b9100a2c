#pragma once
// Atomic output files: every file the library writes goes through writeFileAtomic, so an
// interrupted or failing run never leaves a half-written file under the final name.
#include <string>

namespace avin
{
    /** Write @p bytes to @p path atomically: the bytes go to a temporary file in the same
     *  directory (same file system, so the rename is atomic), which is then renamed over @p path.
     *  An existing file at @p path is replaced; on success no temporary file is left behind.
     *  The temporary file is fsync'ed before the rename and the directory after it, so a power
     *  loss leaves the old or the whole new file; temporary files of writers that were killed
     *  (`.<name>.tmp.<pid>.<n>` of a pid no longer running) are removed on the next write.
     *  @throws avin::Error naming @p path and the system's reason; on failure the temporary file is
     *  removed and @p path is left as it was. */
    void writeFileAtomic(const std::string &path, const std::string &bytes);
}  // namespace avin
