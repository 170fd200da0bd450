#pragma once
// The placing-point sampling flags shared by gen_training and eval_placer: --region (a box in the world
// frame W, m), --placing-points (all cloud points, or the cloud's upper surface; training_data.h) and
// --candidates (all draws, or only start poses that do not cut into the rack: CandidateSet); and the
// trainer choices shared by train_placer and eval_placer (class weighting, grid-search criterion).
#include <string>

#include "common/cli.h"
#include "dishload/learn/classifier.h"
#include "dishload/learn/training_data.h"

namespace dishload::cli {

/// Registers --region, --placing-points and --candidates.
void AddSamplingFlags(CommandLine* cl);

/// Sets options->region_lo / region_hi, options->placing_points and options->candidates from the parsed
/// flags; throws UsageError for a malformed box or an unknown --placing-points or --candidates value.
void ApplySamplingFlags(const CommandLine& cl, TrainingOptions* options);

/// "balanced" or "none"; throws UsageError naming --`flag` otherwise.
ClassWeighting ParseWeightingFlag(const std::string& flag, const std::string& value);

/// "balanced" (balanced error), "error" or "picks" (expected picks); throws UsageError naming --`flag`
/// otherwise.
CvMetric ParseCvMetricFlag(const std::string& flag, const std::string& value);

}  // namespace dishload::cli
