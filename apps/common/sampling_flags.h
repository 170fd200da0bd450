#pragma once
// The placing-point sampling flags shared by gen_training and eval_placer: --region (a box in the world
// frame W, m) and --placing-points (all cloud points, or the cloud's upper surface; training_data.h).
#include "common/cli.h"
#include "dishload/learn/training_data.h"

namespace dishload::cli {

/// Registers --region and --placing-points.
void AddSamplingFlags(CommandLine* cl);

/// Sets options->region_lo / region_hi and options->placing_points from the parsed flags; throws
/// UsageError for a malformed box or an unknown --placing-points value.
void ApplySamplingFlags(const CommandLine& cl, TrainingOptions* options);

}  // namespace dishload::cli
