// The disambiguation report: report.md with our figures beside the paper's Table I, one line per
// run, and a picture for every run (the two-gripper view with the observed contour, the MAP
// state's predicted contour and the DTW alignment between them, like the paper's Figs. 5–6).
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "unfurl/align/contour_features.hpp"
#include "unfurl/core/result.hpp"
#include "unfurl/eval/disambiguation.hpp"

namespace unfurl::eval {

struct RunRecord {
  Disambiguation result;
  std::vector<std::string> candidate_ids;
  cv::Mat3b picture;
};

struct SettingResults {
  std::string setting;  // correct | variants | all
  std::vector<RunRecord> runs;
  std::vector<std::string> world_failures;  // runs the world could not play (not scored)
};

// The run's view frame through estimate::draw_view_alignment with the MAP prediction. Empty when
// the run has no frames.
cv::Mat3b alignment_picture(const WorldSequence& sequence, const Disambiguation& result,
                            const estimate::EstimatorParameters& parameters);

// Writes dir/report.md and dir/<setting>-<run>.png atomically; `command` is quoted in the report
// so anyone can rerun it.
Status write_disambiguation_report(const std::string& dir, std::span<const SettingResults> settings,
                                   const std::string& command, const std::string& parameters_note);

}  // namespace unfurl::eval
