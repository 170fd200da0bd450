#pragma once
/// @file
/// Writing files so that a failure never leaves a half-written output, and printing numbers so that they
/// read back exactly.

#include <string>

namespace dishload {

/// Writes `contents` to a temporary file beside `path` (unique per process), flushes it to the disk and
/// renames it over `path`, so readers see the old file or the new one, never a part. Throws FileError naming
/// `path` on any failure (the temporary file is removed).
void WriteFileAtomically(const std::string& path, const std::string& contents);

/// The shortest "%.{15,16,17}g" text that reads back to exactly `v` with strtod.
std::string FormatRoundTrip(double v);

}  // namespace dishload
