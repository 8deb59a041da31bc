// unfurl-fit: fits the estimator's parameters by maximum likelihood on the training garments,
// from labelled observations generated in the world (ground truth from the world).
//
//   unfurl-fit --train garments/train --runs 36 --out firmware-config/estimator.yaml
//       [--test garments/test] [--seed 7] [--jobs 2] [--tables DIR] [--regrasps 2]
//       [--labels LABELS.json] [--paper-model] [--contour-fit decisions|true-states]
//       [--weights fit|defaults] [--fold off|fit] [--world-iterations 30]
//
// Refuses a training set that shares a garment with the test set (same id, or same type and
// measurements within 5 mm): parameters fitted on test garments would make the evaluation
// meaningless. Fits λ (lowest-point transitions), μ and σ_h (height residuals), f and d (by
// default for decisions: each run's two-gripper view among all the training articles, after its
// heights and transitions, the density that best tells the right states from the rest —
// estimate::fit_contour_density_for_decisions; with --contour-fit true-states the paper's fit to
// the true state's DTW costs alone); with the decisions fit, the contour's feature weights too
// (estimate::fit_feature_weights on each view's likeliest states, then f and d again on all
// states at the fitted weights; --weights defaults keeps align's defaults). The
// transition and height models have an outlier part beyond the paper (a uniform row, a uniform
// height: EstimatorParameters), fitted with them, and the transition a fold part that reads the
// hold's height (with --fold fit, after the heights: estimate::fit_lambda_with_fold; off by
// default, README "The folded hang"); --paper-model fits §IV's models alone.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "unfurl/core/allocator.hpp"
#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/estimator_config.hpp"
#include "unfurl/estimate/feature_weight_fit.hpp"
#include "unfurl/estimate/parameter_fit.hpp"
#include "unfurl/eval/training_labels.hpp"
#include "unfurl/eval/world_sequence.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace {

using namespace unfurl;

struct Args {
  std::string train = "garments/train", test = "garments/test";
  std::string out = "firmware-config/estimator.yaml";
  std::string calibration = "firmware-config/camera.yaml", robot = "firmware-config/pr2.yaml";
  std::string hang = "unfurld", daemon_config = "firmware-config/unfurld.yaml";
  std::string tables, labels;
  std::string contour_fit = "decisions";
  std::string weights = "fit";
  std::string fold = "off";
  int runs = 36, jobs = 2, regrasps = 2;
  // MuJoCo's CG iterations per step in the world (the world's default unless given).
  int world_iterations = world::ClothParameters{}.solver_iterations;
  bool paper_model = false;
  std::uint64_t seed = 7;
};

int fail(const std::string& message) {
  std::cerr << "unfurl-fit: " << message << "\n";
  return 1;
}

// How far below the deepest vertex of `held`'s hang the vertex really grasped hung, and how many
// vertices hung deeper: the evidence behind λ, for a person to look at (--labels).
nlohmann::json transition_json(const estimate::LabelledTransition& t,
                               const estimate::CandidateArticle& candidate) {
  const auto& hanging = candidate.hanging;
  float deepest = 0;
  int deeper = 0;
  for (int j = 0; j < hanging.vertex_count; ++j) {
    if (t.held_kept && j == t.held) continue;
    deepest = std::max(deepest, hanging.depth(t.held, j));
    if (hanging.depth(t.held, j) > hanging.depth(t.held, t.grasped)) ++deeper;
  }
  nlohmann::json json = {{"held", t.held},
                         {"grasped", t.grasped},
                         {"second_grasp", t.held_kept},
                         {"below_deepest_m", deepest - hanging.depth(t.held, t.grasped)},
                         {"vertices_deeper", deeper},
                         {"hold_simulated_height_m", hanging.height_m[size_t(t.held)]}};
  json["floor_below_m"] =
      std::isfinite(t.floor_below_m) ? nlohmann::json(t.floor_below_m) : nlohmann::json(nullptr);
  json["hold_height_m"] =
      std::isfinite(t.hold_height_m) ? nlohmann::json(t.hold_height_m) : nlohmann::json(nullptr);
  return json;
}

bool same_garment(const garment::GarmentSpec& a, const garment::GarmentSpec& b) {
  if (a.id == b.id) return true;
  if (a.type != b.type) return false;
  for (const auto& [name, value] : a.measurements_m) {
    if (std::abs(value - b.measurements_m.at(name)) > 0.005) return false;
  }
  return true;
}

void progress_bar(const char* what, int done, int total, const std::string& line) {
  const int width = 30, filled = total > 0 ? width * done / total : width;
  std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d  %s\033[K", what, filled,
               "##############################", width - filled, "", done, total, line.c_str());
  if (done == total) std::fprintf(stderr, "\n");
}

int run(const Args& args) {
  auto train = garment::load_garment_dir(args.train);
  if (!train) return fail(train.error().message);
  auto test = garment::load_garment_dir(args.test);
  if (!test) return fail(cat("--test: ", test.error().message));
  for (const auto& t : *train) {
    for (const auto& u : *test) {
      if (same_garment(t, u)) {
        return fail(cat("refusing to fit: training garment ", t.id, " (", t.source,
                        ") is the test garment ", u.id, " (", u.source,
                        "); fit on garments the evaluation never sees"));
      }
    }
  }
  auto loaded_settings =
      eval::load_world_sequence_settings(args.hang, args.daemon_config, args.robot);
  if (!loaded_settings) return fail(loaded_settings.error().message);
  eval::WorldSequenceSettings world_settings = *loaded_settings;
  world_settings.lowest_point_regrasps = args.regrasps;
  world_settings.cloth.solver_iterations = args.world_iterations;
  auto cameras = eval::load_sequence_cameras(args.calibration, args.robot, world_settings);
  if (!cameras) return fail(cameras.error().message);

  ThreadPool pool(2);
  estimate::CandidateOptions candidate_options;
  candidate_options.table_cache_dir = args.tables;
  auto candidates = estimate::build_candidates(
      *train, pool, candidate_options, [](size_t done, size_t total, const std::string& id) {
        progress_bar("tables", int(done), int(total), id);
      });
  if (!candidates) return fail(candidates.error().message);

  const auto sequences =
      eval::run_world_sequences(*train, args.runs, args.seed, *cameras, world_settings, args.jobs,
                                [](int done, int total, const std::string& line) {
                                  progress_bar("world ", done, total, line);
                                });

  // The world renders both eyes: a height without the stereo tip is neither fitted nor applied
  // (EstimatorParameters::height_requires_stereo).
  const estimate::EstimatorParameters start = [] {
    estimate::EstimatorParameters p;
    p.height_requires_stereo = true;
    return p;
  }();
  estimate::PairSimulationCache cache(0.01, args.tables);
  std::vector<estimate::LabelledTransition> transitions;
  std::vector<double> residuals, costs;
  int world_failures = 0, skipped = 0;
  nlohmann::json labels_out = nlohmann::json::array();
  for (size_t r = 0; r < sequences.size(); ++r) {
    progress_bar("labels", int(r + 1), int(sequences.size()), "");
    if (!sequences[r]) {
      ++world_failures;
      continue;
    }
    int article = -1;
    for (size_t a = 0; a < candidates->size(); ++a) {
      if ((*candidates)[a].id == sequences[r]->garment_id) article = int(a);
    }
    const auto labels =
        eval::label_sequence(*sequences[r], *candidates, article, start, cache, pool);
    transitions.insert(transitions.end(), labels.transitions.begin(), labels.transitions.end());
    residuals.insert(residuals.end(), labels.height_residuals_m.begin(),
                     labels.height_residuals_m.end());
    if (labels.true_state_cost) costs.push_back(*labels.true_state_cost);
    skipped += int(labels.skipped.size());
    nlohmann::json record{{"garment", sequences[r]->garment_id},
                          {"seed", sequences[r]->seed},
                          {"height_residuals_m", labels.height_residuals_m},
                          {"height_observed_m", labels.height_observed_m},
                          {"height_truths_m", labels.height_truths_m},
                          {"height_single_m", labels.height_single_m},
                          {"height_stereo_m", labels.height_stereo_m},
                          {"transitions", nlohmann::json::array()},
                          {"skipped", labels.skipped}};
    for (const auto& t : labels.transitions) {
      record["transitions"].push_back(transition_json(t, (*candidates)[article]));
    }
    if (labels.true_state_cost) record["true_state_cost"] = *labels.true_state_cost;
    labels_out.push_back(std::move(record));
    for (const auto& why : labels.skipped) {
      std::fprintf(stderr, "  %s seed %llu: skipped %s\n", sequences[r]->garment_id.c_str(),
                   static_cast<unsigned long long>(sequences[r]->seed), why.c_str());
    }
  }
  if (transitions.empty() || residuals.size() < 2 || costs.size() < 2) {
    return fail(cat("too few labelled observations (", transitions.size(), " transitions, ",
                    residuals.size(), " heights, ", costs.size(), " view costs, ", world_failures,
                    " world failures)"));
  }
  if (!args.labels.empty()) {
    if (auto written = write_file_atomic(args.labels, labels_out.dump(1) + "\n"); !written) {
      return fail(written.error().message);
    }
  }
  const double height_range_m = estimate::EstimatorParameters{}.height_outlier_range_m;
  const auto height = args.paper_model
                          ? estimate::fit_gaussian(residuals, 0.005)
                          : estimate::fit_height_mixture(residuals, 0.005, height_range_m);
  // The fold part of the transition reads the heights through μ and σ_h: fitted after them.
  estimate::EstimatorParameters height_model = start;
  height_model.mu_m = height.mean;
  height_model.sigma_h_m = height.sigma;
  estimate::FoldFit fold;
  if (args.paper_model || args.fold == "off") {
    fold.lambda = fold.without_fold =
        estimate::fit_lambda(transitions, *candidates, !args.paper_model);
  } else {
    fold = estimate::fit_lambda_with_fold(transitions, *candidates, height_model);
  }
  const estimate::LambdaFit& lambda = fold.lambda;
  const bool with_fold = std::isfinite(fold.shortfall_m);
  // For the header: what the wide part adds over the core and the uniform part alone.
  const auto height_without_wide =
      args.paper_model ? height
                       : estimate::fit_gaussian_with_outliers(residuals, 0.005, height_range_m);
  const auto contour = estimate::fit_contour_density(costs);

  estimate::EstimatorConfig config;
  config.parameters = start;
  config.parameters.lambda_per_m = lambda.lambda_per_m;
  config.parameters.lowest_point_outlier_fraction = lambda.outlier_fraction;
  config.parameters.fold_shortfall_m = fold.shortfall_m;
  config.parameters.fold_softness_m = fold.softness_m;
  config.parameters.mu_m = height.mean;
  config.parameters.sigma_h_m = height.sigma;
  config.parameters.height_outlier_fraction = height.outlier_fraction;
  config.parameters.height_outlier_range_m = height_range_m;
  config.parameters.height_wide_fraction = height.wide_fraction;
  config.parameters.height_wide_sigma_m =
      args.paper_model ? start.height_wide_sigma_m : height.wide_sigma;
  config.parameters.contour_uniform_cost = contour.uniform_cost;
  config.parameters.contour_decay_per_cost = contour.decay_per_cost;
  std::optional<estimate::DecisionContourFit> decisions, decisions_at_defaults;
  std::optional<estimate::FeatureWeightFit> weight_fit;
  if (args.contour_fit == "decisions") {
    // Each run's view as the estimator meets it: over all the training articles, after the heights
    // and transitions under the parameters just fitted.
    // A view that cannot be labelled fails the same way each time: counted on the first pass.
    const auto label_views = [&](const char* what,
                                 const std::optional<eval::WeightFitSampling>& sampling,
                                 bool count_skipped) {
      std::vector<estimate::LabelledView> views;
      for (size_t r = 0; r < sequences.size(); ++r) {
        if (!sequences[r]) continue;
        progress_bar(what, int(r + 1), int(sequences.size()), sequences[r]->garment_id);
        auto view = eval::label_view_decision(*sequences[r], *candidates, config.parameters, cache,
                                              pool, {}, sampling);
        if (!view) {
          std::fprintf(
              stderr, "  %s seed %llu: view skipped: %s\n", sequences[r]->garment_id.c_str(),
              static_cast<unsigned long long>(sequences[r]->seed), view.error().message.c_str());
          if (count_skipped) ++skipped;
          continue;
        }
        views.push_back(std::move(view).value());
      }
      return views;
    };
    const bool fit_weights = args.weights == "fit";
    auto views = label_views(
        "views ", fit_weights ? std::optional(eval::WeightFitSampling{}) : std::nullopt, true);
    bool any_right = false;
    for (const auto& view : views) {
      for (char right : view.correct) any_right = any_right || right;
    }
    if (!any_right) {
      return fail(cat("no view has a right state among its live ones (", views.size(),
                      " views): nothing to fit f and d for decisions on"));
    }
    decisions = estimate::fit_contour_density_for_decisions(views, contour.uniform_cost,
                                                            contour.decay_per_cost);
    if (fit_weights) {
      weight_fit = estimate::fit_feature_weights(
          views, config.parameters.feature_weights, decisions->uniform_cost,
          decisions->decay_per_cost, config.parameters.dtw_band, pool,
          [](size_t done, size_t total) { progress_bar("weights", int(done), int(total), ""); });
      config.parameters.feature_weights = weight_fit->weights;
      // The fit saw the kept states alone: every state rescored at the fitted weights, and f and
      // d fitted again on them all.
      views.clear();
      views = label_views("rescore", std::nullopt, false);
      decisions_at_defaults = decisions;
      decisions = estimate::fit_contour_density_for_decisions(
          views, weight_fit->density.uniform_cost, weight_fit->density.decay_per_cost);
    }
    config.parameters.contour_uniform_cost = decisions->uniform_cost;
    config.parameters.contour_decay_per_cost = decisions->decay_per_cost;
  }
  for (const auto& spec : *train) config.training_set.push_back(spec.id);
  config.fitted_by = cat(
      "unfurl-fit --train ", args.train, " --runs ", args.runs, " --seed ", args.seed,
      " --regrasps ", args.regrasps, " --hang ", args.hang,
      args.hang == "unfurld" ? cat(" --daemon-config ", args.daemon_config) : "",
      args.paper_model ? " --paper-model" : "",
      args.contour_fit == "decisions" ? "" : " --contour-fit true-states",
      args.contour_fit == "decisions" && args.weights == "defaults" ? " --weights defaults" : "",
      args.fold == "fit" && !args.paper_model ? " --fold fit" : "",
      args.world_iterations == world::ClothParameters{}.solver_iterations
          ? std::string()
          : cat(" --world-iterations ", args.world_iterations));
  const std::string summary = cat(
      "Maximum-likelihood fit on the training garments in the world (never the test set).\n",
      "Regenerate: ", config.fitted_by, "\n", "lambda",
      args.paper_model ? ""
      : with_fold      ? ", its outlier fraction and the fold part"
                       : " and its outlier fraction",
      " from ", lambda.samples, " lowest-point transitions (log-likelihood ", lambda.log_likelihood,
      !with_fold
          ? ""
          : cat("; without the fold part ", fold.without_fold.log_likelihood, " at lambda ",
                fold.without_fold.lambda_per_m, ", outliers ", fold.without_fold.outlier_fraction),
      ")\n", "mu, sigma_h",
      args.paper_model ? "" : ", the wide part and the height outlier fraction", " from ",
      height.samples, " heights (log-likelihood ", height.log_likelihood,
      args.paper_model ? "" : cat("; without the wide part ", height_without_wide.log_likelihood),
      ")\n",
      decisions
          ? cat("f, d for decisions from ", decisions->views,
                " views among the training articles: log P(right | view) summed ",
                decisions->log_likelihood, ", the likeliest state right in ",
                decisions->right_decisions,
                weight_fit ? cat(" at the fitted weights (with the weight fit's f ",
                                 weight_fit->density.uniform_cost, ", d ",
                                 weight_fit->density.decay_per_cost, ": ")
                           : cat(" (with the true-state fit's f ", contour.uniform_cost, ", d ",
                                 contour.decay_per_cost, ": "),
                decisions->start_log_likelihood, ", ", decisions->start_right_decisions, ")\n")
          : cat("f, d from ", contour.samples, " true-state DTW costs (log-likelihood ",
                contour.log_likelihood, ")\n"),
      weight_fit
          ? cat("feature weights for decisions (position ", weight_fit->weights.position,
                ", first derivative ", weight_fit->weights.first_derivative, ", second derivative ",
                weight_fit->weights.second_derivative, ") from ", weight_fit->settings,
                " settings on the views' likeliest states: log P(right | view) summed ",
                weight_fit->density.log_likelihood, ", right in ",
                weight_fit->density.right_decisions, " (the defaults: ",
                weight_fit->start.log_likelihood, ", ", weight_fit->start.right_decisions,
                "); over all states at the defaults ", decisions_at_defaults->log_likelihood, ", ",
                decisions_at_defaults->right_decisions, "\n")
          : std::string(
                "Feature weights are not fitted (the defaults of align/contour_features.hpp).\n"),
      world_failures, " world runs failed, ", skipped, " observations skipped.");
  if (auto written = write_file_atomic(args.out, to_yaml(config, summary)); !written) {
    return fail(written.error().message);
  }
  std::printf(
      "%s\nwrote %s: lambda %.1f /m (outliers %.3f), mu %.4f m, sigma_h %.4f m (wide %.3f, "
      "sigma %.4f m; outliers %.3f), f %.1f, d %.5f\n",
      summary.c_str(), args.out.c_str(), lambda.lambda_per_m, lambda.outlier_fraction, height.mean,
      height.sigma, height.wide_fraction, height.wide_sigma, height.outlier_fraction,
      config.parameters.contour_uniform_cost, config.parameters.contour_decay_per_cost);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  unfurl::keep_freed_heap_memory();  // many predicted contours: core/allocator.hpp
  CLI::App app{"unfurl-fit: maximum-likelihood estimator parameters from training garments"};
  Args args;
  app.add_option("--train", args.train, "training garments (directory)");
  app.add_option("--test", args.test, "the test set, which the training set must not overlap");
  app.add_option("--runs", args.runs, "world runs")->check(CLI::PositiveNumber);
  app.add_option("--out", args.out, "estimator parameters file (YAML), written atomically");
  app.add_option("--seed", args.seed, "seed of the first run");
  app.add_option("--jobs", args.jobs, "worlds run in parallel")->check(CLI::Range(1, 16));
  app.add_option("--regrasps", args.regrasps, "lowest-point regrasps per run")
      ->check(CLI::Range(0, 10));
  app.add_option("--tables", args.tables,
                 "cache directory of the hanging tables and the views' pair simulations");
  app.add_option("--labels", args.labels,
                 "also write every labelled observation (JSON), for a person to look at");
  app.add_flag("--paper-model", args.paper_model,
               "fit the paper's transition and height models, without their outlier parts");
  app.add_option("--contour-fit", args.contour_fit,
                 "f and d for decisions (each view among all the training articles) or from the "
                 "true states' DTW costs alone (the paper's)")
      ->check(CLI::IsMember({"decisions", "true-states"}))
      ->capture_default_str();
  app.add_option("--weights", args.weights,
                 "the contour's feature weights fitted for decisions with f and d, or the "
                 "defaults kept (align/contour_features.hpp)")
      ->check(CLI::IsMember({"fit", "defaults"}))
      ->capture_default_str();
  app.add_option("--fold", args.fold,
                 "the transition's fold part (a hold read short hangs folded: "
                 "estimate::fit_lambda_with_fold) fitted, or left out")
      ->check(CLI::IsMember({"off", "fit"}))
      ->capture_default_str();
  app.add_option("--world-iterations", args.world_iterations,
                 "MuJoCo's CG iterations per step in the world (it rarely stops earlier)")
      ->check(CLI::Range(5, 500))
      ->capture_default_str();
  app.add_option("--calibration", args.calibration, "camera calibration (YAML)");
  app.add_option("--hang", args.hang,
                 "where the world hangs the garment and the head looks: unfurld (the daemon's "
                 "hang, from --daemon-config) or beside-table")
      ->capture_default_str();
  app.add_option("--daemon-config", args.daemon_config, "unfurld.yaml, for --hang unfurld")
      ->capture_default_str();
  app.add_option("--robot", args.robot, "robot model (YAML)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // 2: usage (README's exit statuses)
  }
  return run(args);
}
