#pragma once
/// @file
/// Writing files so that a failure never leaves a half-written output, and printing numbers so that they
/// read back exactly.

#include <functional>
#include <string>

namespace dishload {

/// Writes `contents` to a temporary file beside `path`, flushes it to the disk and renames it over `path`,
/// so readers see the old file or the new one, never a part. Throws FileError naming `path` on any failure
/// (the temporary file is removed; an existing file at `path` is left as it was).
void WriteFileAtomically(const std::string& path, const std::string& contents);

/// The same for writers that need a file name of their own (a third-party library's writer, a stream):
/// `write` is called once with the temporary path (hidden, in the directory of `path`, unique per process
/// and call) and must create and fill that file, throwing on failure; the file is then synced and renamed
/// over `path`. Whatever `write` throws is rethrown after the temporary file is removed.
void WriteFileAtomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

/// The shortest "%.{15,16,17}g" text that reads back to exactly `v` with strtod.
std::string FormatRoundTrip(double v);

}  // namespace dishload
