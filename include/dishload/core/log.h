#pragma once
/// @file
/// Warnings that a caller should see but that do not stop the work (a mesh that is not watertight and got
/// its mass properties another way, points dropped for being NaN). They go to a process-wide sink: stderr
/// by default; tests install their own to check or to fail on warnings.

#include <functional>
#include <string>

namespace dishload {

using WarningSink = std::function<void(const std::string& message)>;

/// Reports a warning to the current sink. Thread-safe.
void Warn(const std::string& message);

/// Replaces the sink; an empty function restores the default (stderr). Returns the previous sink.
WarningSink SetWarningSink(WarningSink sink);

}  // namespace dishload
