#include "common/sampling_flags.h"

namespace dishload::cli {

void AddSamplingFlags(CommandLine* cl) {
  cl->AddString("region", "", "only sample placing points inside this box: 'x0 y0 z0 x1 y1 z1' (m, W)");
  cl->AddString("placing-points", "all",
                "cloud points to draw placing points from: all, or upper (the cloud's upper surface: no point "
                "higher by > 1 mm within 5 mm horizontally; training_data.h)");
  cl->AddString("candidates", "all",
                "which draws become examples: all, or feasible (a start pose that cuts into the rack is redrawn "
                "from the example's own stream after one contact query, without simulating; training_data.h)");
}

void ApplySamplingFlags(const CommandLine& cl, TrainingOptions* options) {
  if (!cl.GetString("region").empty()) {
    const auto b = ParseNumberList("region", cl.GetString("region"), 6);
    options->region_lo = Eigen::Vector3d(b[0], b[1], b[2]);
    options->region_hi = Eigen::Vector3d(b[3], b[4], b[5]);
  }
  const std::string points = cl.GetString("placing-points");
  if (points == "upper") {
    options->placing_points = PlacingPointSet::kUpperSurface;
  } else if (points != "all") {
    throw UsageError("--placing-points must be all or upper, got '" + points + "'");
  }
  const std::string candidates = cl.GetString("candidates");
  if (candidates == "feasible") {
    options->candidates = CandidateSet::kFeasible;
  } else if (candidates != "all") {
    throw UsageError("--candidates must be all or feasible, got '" + candidates + "'");
  }
}

ClassWeighting ParseWeightingFlag(const std::string& flag, const std::string& value) {
  if (value == "balanced") return ClassWeighting::kBalanced;
  if (value == "none") return ClassWeighting::kNone;
  throw UsageError("--" + flag + " must be balanced or none, got '" + value + "'");
}

CvMetric ParseCvMetricFlag(const std::string& flag, const std::string& value) {
  if (value == "balanced") return CvMetric::kBalancedError;
  if (value == "error") return CvMetric::kError;
  if (value == "picks") return CvMetric::kExpectedPicks;
  throw UsageError("--" + flag + " must be balanced, error or picks, got '" + value + "'");
}

}  // namespace dishload::cli
