#include "unfurl/eval/disambiguation_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/view_picture.hpp"
#include "unfurl/vision/render.hpp"

namespace unfurl::eval {

namespace {

struct PaperRow {
  const char* article;
  const char* grasp;
};

// Table I of the paper (§VII-B).
PaperRow paper_row(const std::string& setting) {
  if (setting == "correct") return {"–", "94.87%"};
  if (setting == "variants") return {"64.10%", "94.87%"};
  return {"92.31%", "89.74%"};
}

const char* setting_title(const std::string& setting) {
  if (setting == "correct") return "Correct article only";
  if (setting == "variants") return "With transformed articles (±10 cm)";
  return "All test articles";
}

std::string percent(int count, int total) {
  if (total == 0) return "–";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f%% (%d/%d)", 100.0 * count / total, count, total);
  return text;
}

std::string verdict(const Disambiguation& r, std::span<const std::string> ids) {
  if (!r.failure.empty()) return cat("FAILED: ", r.failure);
  const std::string article =
      r.map_article >= 0 && r.map_article < int(ids.size()) ? ids[r.map_article] : "?";
  char text[200];
  std::snprintf(text, sizeof text, "MAP %s (P=%.2f) (%d,%d); truth %s (%d,%d); error %.3f m",
                article.c_str(), r.map_article_probability, r.map_grasp.first_vertex,
                r.map_grasp.second_vertex, r.garment_id.c_str(), r.truth_vertices[0],
                r.truth_vertices[1], r.grasp_error_m);
  return text;
}

std::string probability_text(double p) {
  char text[32];
  std::snprintf(text, sizeof text, p >= 0.01 || p == 0 ? "%.2f" : "%.0e", p);
  return text;
}

// Column titles for the updates of a truth trace: "height 1", "regrasp 1", ….
std::vector<std::string> update_titles(std::span<const TruthMass> trace) {
  std::vector<std::string> titles;
  int heights = 0, regrasps = 0;
  for (const auto& t : trace) {
    switch (t.update) {
      case BeliefUpdate::height:
        titles.push_back(cat("height ", ++heights));
        break;
      case BeliefUpdate::lowest_point_regrasp:
        titles.push_back(cat("regrasp ", ++regrasps));
        break;
      default:
        titles.push_back(to_string(t.update));
    }
  }
  return titles;
}

// The table of where the truth's mass went, one row per run and the median row.
void write_truth_trace(std::ostringstream& md, std::span<const RunRecord> runs) {
  std::span<const TruthMass> longest;
  for (const auto& run : runs) {
    if (run.result.truth_trace.size() > longest.size()) longest = run.result.truth_trace;
  }
  if (longest.empty()) return;
  const std::vector<std::string> titles = update_titles(longest);
  md << "\nWhere the truth's mass went: after each update, the mass of the true article's states "
        "within 5 cm of the points really held, (in brackets) the true article's marginal, and the "
        "true article's vertex each gripper holds (×n: the gripper pins n world vertices, several "
        "layers). The largest drop names the update that divided the first figure most.\n\n| run |";
  for (const auto& t : titles) md << " " << t << " |";
  md << " largest drop |\n|---|";
  for (size_t k = 0; k <= titles.size(); ++k) md << "---|";
  md << "\n";
  std::vector<std::vector<double>> columns(titles.size());
  for (size_t r = 0; r < runs.size(); ++r) {
    const auto& trace = runs[r].result.truth_trace;
    if (trace.empty()) continue;
    md << "| " << r << " |";
    double worst_ratio = 1;
    std::string worst = "–";
    for (size_t k = 0; k < titles.size(); ++k) {
      if (k >= trace.size()) {
        md << " |";
        continue;
      }
      columns[k].push_back(trace[k].near_truth);
      md << " " << probability_text(trace[k].near_truth) << " ("
         << probability_text(trace[k].article) << ")";
      for (int g = 0; g < 2; ++g) {
        if (trace[k].held_vertex[size_t(g)] < 0) continue;
        md << (g == 0 ? " L" : " R") << trace[k].held_vertex[size_t(g)];
        if (trace[k].pinned_count[size_t(g)] > 1) md << "×" << trace[k].pinned_count[size_t(g)];
      }
      md << " |";
      if (k == 0) continue;
      const double before = trace[k - 1].near_truth, after = trace[k].near_truth;
      const double ratio = before > 0 ? after / before : 1;
      if (ratio < worst_ratio) {
        worst_ratio = ratio;
        worst = cat(titles[k], " (×", probability_text(ratio), ")");
      }
    }
    md << " " << worst << " |\n";
  }
  md << "| median |";
  for (auto& column : columns) {
    if (column.empty()) {
      md << " |";
      continue;
    }
    std::nth_element(column.begin(), column.begin() + long(column.size() / 2), column.end());
    md << " " << probability_text(column[column.size() / 2]) << " |";
  }
  md << " |\n";
}

// Shortfalls up to this are the simulation's lowest point (mesh resolution, tape-measure noise).
constexpr double kSameLowest_m = 0.015;

std::string hang_cell(const HangComparison& h) {
  char text[160];
  const int used =
      std::snprintf(text, sizeof text, "%d: %.2f/%.2f m, lowest %d (%.1f cm)", h.held,
                    h.world_hang_m, h.simulated_hang_m, h.world_lowest, 100 * h.lowest_shortfall_m);
  if (h.grasped >= 0 && h.grasped != h.world_lowest && used > 0 && used < int(sizeof text)) {
    std::snprintf(text + used, sizeof text - size_t(used), "; took %d (%.1f cm)", h.grasped,
                  100 * h.grasped_shortfall_m);
  }
  return text;
}

std::string hang_title(size_t position) {
  return position == 0 ? std::string("after the pick-up") : cat("after regrasp ", position);
}

// The world's one-gripper hangs against the simulation's (eval/hang_comparison.hpp): a summary
// per hang of the sequence and one row per run. The world sequences are the same in every
// setting, so this is written once.
void write_hang_comparison(std::ostringstream& md, std::span<const RunRecord> runs) {
  // Columns by the step a hang followed (a hang the truth says nothing held is left out of its
  // run, not shifted into the next column).
  size_t longest = 0;
  for (const auto& run : runs) {
    for (const auto& h : run.result.hangs) longest = std::max(longest, h.step + 1);
  }
  if (longest == 0) return;
  const auto hang_at = [](const RunRecord& run, size_t step) -> const HangComparison* {
    for (const auto& h : run.result.hangs) {
      if (h.step == step) return &h;
    }
    return nullptr;
  };
  md << "\n## How the world hangs against the simulation\n\n"
     << "After each one-gripper hang: the true article's vertex held, the world's hang (the "
        "gripper's height above the cloth's lowest point) against the simulated h_sim, both at "
        "most the gripper's height above the floor, and the vertex lowest in the world with how "
        "much shallower the simulation hangs it than its deepest vertex (the lowest-point "
        "transition gives it e^(−λ·shortfall) of the deepest's weight, or only its uniform part "
        "ε_t/N). \"took\": the gripper closed on another vertex than the lowest.\n\n"
     << "| hang | hangs | lowest ≤ 1.5 cm short | 1.5–5 cm short | > 5 cm short | took "
        "another, > 2 cm shallower | world hang < 85% of simulated | median world/simulated |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (size_t position = 0; position < longest; ++position) {
    int count = 0, same = 0, near = 0, far = 0, other = 0, short_hang = 0;
    std::vector<double> ratios;
    for (const auto& run : runs) {
      const HangComparison* found = hang_at(run, position);
      if (!found) continue;
      const HangComparison& h = *found;
      ++count;
      same += h.lowest_shortfall_m <= kSameLowest_m;
      near += h.lowest_shortfall_m > kSameLowest_m && h.lowest_shortfall_m <= 0.05;
      far += h.lowest_shortfall_m > 0.05;
      other += h.grasped >= 0 && h.grasped_shortfall_m > h.lowest_shortfall_m + 0.02;
      short_hang += h.world_hang_m < 0.85 * h.simulated_hang_m;
      if (h.simulated_hang_m > 0) ratios.push_back(h.world_hang_m / h.simulated_hang_m);
    }
    std::sort(ratios.begin(), ratios.end());
    md << "| " << hang_title(position) << " | " << count << " | " << same << " | " << near << " | "
       << far << " | " << other << " | " << short_hang << " | "
       << (ratios.empty() ? std::string("–") : probability_text(ratios[ratios.size() / 2]))
       << " |\n";
  }
  md << "\n| run | garment |";
  for (size_t position = 0; position < longest; ++position)
    md << " " << hang_title(position) << " |";
  md << "\n|---|---|";
  for (size_t position = 0; position < longest; ++position) md << "---|";
  md << "\n";
  for (size_t r = 0; r < runs.size(); ++r) {
    const auto& hangs = runs[r].result.hangs;
    if (hangs.empty()) continue;
    md << "| " << r << " | " << runs[r].result.garment_id << " |";
    for (size_t position = 0; position < longest; ++position) {
      const HangComparison* h = hang_at(runs[r], position);
      md << " " << (h ? hang_cell(*h) : std::string()) << " |";
    }
    md << "\n";
  }
}

// unfurld's sequence: the same test at its lowest-pair view, before the below-holder grasp, beside
// the last view's (the table above).
void write_lowest_pair_scores(std::ostringstream& md, std::span<const SettingResults> settings) {
  bool any = false;
  for (const auto& s : settings) {
    for (const auto& run : s.runs) any = any || run.result.lowest_pair_view.scored;
  }
  if (!any) return;
  md << "\nunfurld's sequence: the lowest pair was viewed first (the paper's two-gripper view), "
        "then the right gripper let go and took the cloth below the left one for the last view, "
        "scored above. The same test at the lowest-pair view, the runs scored at both:\n\n"
        "| candidate set | runs | article at the lowest pair | grasp at the lowest pair | "
        "article at the last view | grasp at the last view |\n|---|---|---|---|---|---|\n";
  for (const auto& s : settings) {
    int runs = 0, pair_article = 0, pair_grasp = 0, last_article = 0, last_grasp = 0;
    for (const auto& run : s.runs) {
      const ViewScore& pair = run.result.lowest_pair_view;
      if (!pair.scored || !run.result.failure.empty()) continue;
      ++runs;
      pair_article += pair.article_correct;
      pair_grasp += pair.grasp_correct;
      last_article += run.result.article_correct;
      last_grasp += run.result.grasp_correct;
    }
    const bool correct_only = s.setting == "correct";
    md << "| " << setting_title(s.setting) << " | " << runs << " | "
       << (correct_only ? std::string("–") : percent(pair_article, runs)) << " | "
       << percent(pair_grasp, runs) << " | "
       << (correct_only ? std::string("–") : percent(last_article, runs)) << " | "
       << percent(last_grasp, runs) << " |\n";
  }
}

std::string cost_text(double cost) {
  return std::isfinite(cost) ? std::to_string(std::lround(cost)) : std::string("–");
}

}  // namespace

cv::Mat3b alignment_picture(const WorldSequence& sequence, const Disambiguation& result,
                            const estimate::EstimatorParameters& parameters) {
  if (sequence.steps.empty()) return {};
  if (!result.view) return sequence.steps.back().frame.clone();
  cv::Mat3b picture =
      estimate::draw_view_alignment(sequence.steps.back().frame, result.view->observed_px,
                                    result.map_predicted_px, parameters.feature_weights);
  if (result.truth_predicted_px.size() > 1) {
    std::vector<cv::Point> line;
    for (const Eigen::Vector2d& p : result.truth_predicted_px) {
      line.emplace_back(int(std::lround(p.x())), int(std::lround(p.y())));
    }
    cv::polylines(picture, line, false, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  }
  return picture;
}

Status write_disambiguation_report(const std::string& dir, std::span<const SettingResults> settings,
                                   const std::string& command, const std::string& parameters_note) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return Error{cat(dir, ": ", error.message())};
  std::ostringstream md;
  md << "# Disambiguation in the world (the paper's §VII-B, Table I)\n\n"
     << "Command: `" << command << "`\n\nEstimator parameters: " << parameters_note << "\n\n"
     << "Each run: a fresh MuJoCo world with its own noisy copy of the garment, crumpled (seeded), "
        "picked up, lowest point regrasped, then held by two grippers; the estimator sees only "
        "the rendered camera frames and the grippers' poses. Success: the MAP article is the "
        "true one and both MAP grasp points lie within 5 cm (rest shape, up to the garment's "
        "mirror symmetry) of the points really held. Pictures: observed contour green, the MAP "
        "state's predicted contour magenta, DTW correspondences yellow, the true state's "
        "predicted contour cyan. DTW costs: of the MAP state's "
        "and the true state's predicted contours against the observed one — the truth's above "
        "the MAP's is the contour preferring a wrong state.\n\n"
     << "| candidate set | correct article (ours) | correct grasp, 5 cm (ours) | paper: article "
        "| paper: grasp | runs | world failures |\n|---|---|---|---|---|---|---|\n";
  for (const auto& s : settings) {
    int scored = 0, article = 0, grasp = 0;
    for (const auto& run : s.runs) {
      ++scored;
      article += run.result.article_correct;
      grasp += run.result.grasp_correct;
    }
    const PaperRow paper = paper_row(s.setting);
    md << "| " << setting_title(s.setting) << " | "
       << (s.setting == "correct" ? std::string("–") : percent(article, scored)) << " | "
       << percent(grasp, scored) << " | " << paper.article << " | " << paper.grasp << " | "
       << scored << " | " << s.world_failures.size() << " |\n";
  }
  write_lowest_pair_scores(md, settings);
  for (const auto& s : settings) {
    if (std::any_of(s.runs.begin(), s.runs.end(),
                    [](const RunRecord& run) { return !run.result.hangs.empty(); })) {
      write_hang_comparison(md, s.runs);
      break;
    }
  }
  for (const auto& s : settings) {
    md << "\n## " << setting_title(s.setting) << "\n\n";
    for (const auto& w : s.world_failures) md << "- world failure (not scored): " << w << "\n";
    md << "\n| run | garment | seed | result | MAP | grasp error (m) | held vertices (L/R) | "
          "live states at the view | simulations | view m apart | DTW cost: MAP / truth | "
          "estimator s | picture |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (size_t k = 0; k < s.runs.size(); ++k) {
      const auto& run = s.runs[k];
      const auto& r = run.result;
      const std::string png = cat(s.setting, "-", k, ".png");
      if (!run.picture.empty()) {
        if (auto written = vision::write_png(cat(dir, "/", png), run.picture); !written) {
          return written;
        }
      }
      const char* outcome = !r.failure.empty()  ? "failed"
                            : r.grasp_correct   ? "ok"
                            : r.article_correct ? "wrong grasp"
                                                : "wrong article";
      md << "| " << k << " | " << r.garment_id << " | " << r.seed << " | " << outcome << " | "
         << verdict(r, run.candidate_ids) << " | " << r.grasp_error_m << " | "
         << r.held_vertex_count[0] << "/" << r.held_vertex_count[1] << " | " << r.states_before_view
         << " | " << r.contour.simulated << " | " << std::round(r.contour.separation_m * 100) / 100
         << " | " << cost_text(r.map_cost) << " / " << cost_text(r.truth_cost) << " | "
         << r.estimator_wall_s << " | " << (run.picture.empty() ? "" : cat("![](", png, ")"))
         << " |\n";
    }
    write_truth_trace(md, s.runs);
  }
  return write_file_atomic(cat(dir, "/report.md"), md.str());
}

}  // namespace unfurl::eval
