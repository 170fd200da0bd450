#pragma once
// The placing-point sampling flags shared by gen_training and eval_placer: --region (a box in the world
// frame W, m), --placing-points (all cloud points, or the cloud's upper surface; training_data.h) and
// --candidates (all draws, or only start poses that do not cut into the rack: CandidateSet).
#include "common/cli.h"
#include "dishload/learn/training_data.h"

namespace dishload::cli {

/// Registers --region, --placing-points and --candidates.
void AddSamplingFlags(CommandLine* cl);

/// Sets options->region_lo / region_hi, options->placing_points and options->candidates from the parsed
/// flags; throws UsageError for a malformed box or an unknown --placing-points or --candidates value.
void ApplySamplingFlags(const CommandLine& cl, TrainingOptions* options);

}  // namespace dishload::cli
