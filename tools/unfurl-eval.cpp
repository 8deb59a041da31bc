// unfurl-eval: the paper's experiments in the world (MuJoCo cloth, independent of our simulator).
//
//   unfurl-eval disambiguation --candidates garments/test --garments garments/test --runs 40
//       --seed 1 --out out/eval [--jobs 2] [--settings correct,variants,all] [--regrasps 2]
//       [--tables build/tables] [--estimator firmware-config/estimator.yaml] [--record DIR]
//       [--second-grasp lowest-point|below-holder|below-holder-edge|side-extreme]
//       [--second-grasp-depth 0.3] [--shake N] [--shake-amplitude M] [--shake-frequency HZ]
//       (the shake's defaults: --daemon-config's hang.shake_*, for --hang unfurld)
//       [--world-iterations 30] (MuJoCo's CG iterations per step in the world)
//       [--world-triangles 600] (the world's mesh of each garment: finer is thinner cloth)
//
// §VII-B, Table I: each run crumples a garment of --garments in a fresh world, picks it up,
// regrasps the lowest point, spreads it between both grippers, and the estimator identifies the
// article and grasp state from the camera frames alone. With --second-grasp below-holder[-edge]
// the sequence goes on as unfurld's does (the right gripper lets go, then takes the cloth below
// the left one, and they spread again), scored at the last view and at the lowest pair's. The same
// world runs are scored in each setting: `correct` (the true article is the only candidate),
// `variants` (it and four ±10 cm size variants, the paper's experiment 2), `all` (every article of
// --candidates). The report (report.md + PNGs) lists every failure with its cause and picture.
//
//   unfurl-eval end-to-end --garments garments/test --runs 30 --seed 1 --out out/e2e
//       [--candidates garments/test] [--article ID ...] [--tables DIR] [--bin build/bin]
//       [--firmware firmware-config]
//
// §VII-C, Table II: each run is unfurld against a fresh world holding a crumpled garment of
// --garments (round robin, seeds from --seed), driven over the control socket; the report counts
// the runs that reached the desired configuration and the failures by cause.
//
//   unfurl-eval grasp-error --garment garments/test/tshirt_m.yaml
//       --truth RUN/truth-at-identify.json --state 31,94 [--state 102,86 ...]
//
// How far grasp states of the estimator's mesh of the garment (~300 triangles, as unfurld and the
// reports use) are from what the world's grippers held, up to the garment's symmetries (the
// paper's test: both points within 5 cm), e.g. the states unfurld's log names for a run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "unfurl/core/allocator.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/estimator_config.hpp"
#include "unfurl/eval/disambiguation.hpp"
#include "unfurl/eval/disambiguation_report.hpp"
#include "unfurl/eval/end_to_end.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/world_garment.hpp"

namespace {

using namespace unfurl;

struct Args {
  std::string candidates = "garments/test", garments = "garments/test", out = "out/eval";
  std::string calibration = "firmware-config/camera.yaml", robot = "firmware-config/pr2.yaml";
  std::string hang = "unfurld", daemon_config = "firmware-config/unfurld.yaml";
  std::string tables, estimator, record;
  std::string settings = "correct,variants,all";
  std::string bin = "build/bin", firmware = "firmware-config";
  std::vector<std::string> articles;
  std::string garment, truth;
  std::vector<std::string> states;
  int runs = 40, jobs = 2, regrasps = 2;
  std::uint64_t seed = 1;
  std::string second_grasp = "lowest-point";
  double second_grasp_depth_m = 0.30;
  // Unset (negative or 0): as --daemon-config's hang says (for --hang unfurld), else none.
  int shake_cycles = -1;
  double shake_amplitude_m = 0, shake_frequency_hz = 0;
  // MuJoCo's CG iterations per step in the world (the world's default unless given).
  int world_iterations = world::ClothParameters{}.solver_iterations;
  // Triangles of the world's mesh of each garment (the world's default unless given).
  int world_triangles = world::WorldGarmentOptions{}.target_triangles;
};

std::string cat_list(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

int fail(const std::string& message) {
  std::cerr << "unfurl-eval: " << message << "\n";
  return 1;
}

// The paper's experiment 2: the true article and four size variants, ±10 cm on its first two
// measurements.
Result<std::vector<garment::GarmentSpec>> with_variants(const garment::GarmentSpec& spec) {
  std::vector<garment::GarmentSpec> specs{spec};
  const auto& names = garment::measurement_names(spec.type);
  for (size_t m = 0; m < std::min<size_t>(2, names.size()); ++m) {
    for (double delta : {-0.10, +0.10}) {
      auto variant = garment::make_variant(spec, names[m], delta);
      if (!variant) return variant.error();
      specs.push_back(std::move(variant).value());
    }
  }
  return specs;
}

int run_disambiguation(const Args& args) {
  auto loaded_settings =
      eval::load_world_sequence_settings(args.hang, args.daemon_config, args.robot);
  if (!loaded_settings) return fail(loaded_settings.error().message);
  eval::WorldSequenceSettings world_settings = *loaded_settings;
  world_settings.lowest_point_regrasps = args.regrasps;
  world::ShakeSettings& shake = world_settings.scene.shake;
  if (args.shake_cycles >= 0) shake.cycles = args.shake_cycles;
  if (args.shake_amplitude_m > 0) shake.amplitude_m = args.shake_amplitude_m;
  if (args.shake_frequency_hz > 0) shake.frequency_hz = args.shake_frequency_hz;
  world_settings.cloth.solver_iterations = args.world_iterations;
  world_settings.garment.target_triangles = args.world_triangles;
  if (args.second_grasp != "lowest-point") {
    world_settings.below_holder = eval::BelowHolderSequence{
        .depth_m = args.second_grasp_depth_m,
        .aim = args.second_grasp == "below-holder"        ? eval::BelowHolderAim::under_holder
               : args.second_grasp == "below-holder-edge" ? eval::BelowHolderAim::cloth_edge
                                                          : eval::BelowHolderAim::side_extreme};
  }
  auto cameras = eval::load_sequence_cameras(args.calibration, args.robot, world_settings);
  if (!cameras) return fail(cameras.error().message);
  auto truth_specs = garment::load_garment_dir(args.garments);
  if (!truth_specs) return fail(truth_specs.error().message);
  auto candidate_specs = garment::load_garment_dir(args.candidates);
  if (!candidate_specs) return fail(candidate_specs.error().message);
  const auto wanted = split(args.settings, ',');
  for (const auto& s : wanted) {
    if (s != "correct" && s != "variants" && s != "all") {
      return fail(cat("--settings: unknown setting '", s, "' (known: correct, variants, all)"));
    }
  }
  const auto wants = [&](const std::string& s) {
    return std::find(wanted.begin(), wanted.end(), s) != wanted.end();
  };

  ThreadPool pool(2);
  estimate::CandidateOptions candidate_options;
  candidate_options.table_cache_dir = args.tables;
  std::fprintf(stderr, "candidates: building %zu articles (meshes, hanging tables)\n",
               candidate_specs->size());
  auto all = estimate::build_candidates(*candidate_specs, pool, candidate_options,
                                        [](size_t done, size_t total, const std::string& id) {
                                          std::fprintf(stderr, "  [%zu/%zu] %s\n", done, total,
                                                       id.c_str());
                                        });
  if (!all) return fail(all.error().message);

  estimate::EstimatorParameters parameters;
  std::string parameters_note = "placeholder parameters (no estimator file)";
  if (!args.estimator.empty()) {
    auto config = estimate::load_estimator_config(args.estimator);
    if (!config) return fail(config.error().message);
    parameters = config->parameters;
    parameters_note = cat(args.estimator, " (fitted on ", cat_list(config->training_set), ")");
  }
  std::fprintf(stderr, "estimator parameters: %s\n", parameters_note.c_str());
  const estimate::FrameOptions frame_options;
  const auto sequences = eval::run_world_sequences(
      *truth_specs, args.runs, args.seed, *cameras, world_settings, args.jobs,
      [](int done, int total, const std::string& line) {
        std::fprintf(stderr, "world [%d/%d] %s\n", done, total, line.c_str());
      });

  if (!args.record.empty()) {
    for (const auto& sequence : sequences) {
      if (!sequence) continue;
      const std::string dir = cat(args.record, "/", sequence->garment_id, "-", sequence->seed);
      if (auto s = eval::write_observations(dir, eval::observable_part(*sequence)); !s) {
        return fail(s.error().message);
      }
    }
  }
  estimate::PairSimulationCache cache(0.01, args.tables);
  std::vector<eval::SettingResults> results;
  for (const std::string setting : {"correct", "variants", "all"}) {
    if (!wants(setting)) continue;
    eval::SettingResults out;
    out.setting = setting;
    for (int run = 0; run < args.runs; ++run) {
      const auto& sequence = sequences[size_t(run)];
      if (!sequence) {
        out.world_failures.push_back(cat("run ", run, ": ", sequence.error().message));
        continue;
      }
      std::vector<estimate::CandidateArticle> own;
      std::span<const estimate::CandidateArticle> candidates = *all;
      const auto truth_spec =
          std::find_if(truth_specs->begin(), truth_specs->end(),
                       [&](const auto& s) { return s.id == sequence->garment_id; });
      if (setting != "all") {
        std::vector<garment::GarmentSpec> specs{*truth_spec};
        if (setting == "variants") {
          auto v = with_variants(*truth_spec);
          if (!v) return fail(v.error().message);
          specs = std::move(v).value();
        }
        auto built = estimate::build_candidates(specs, pool, candidate_options);
        if (!built) return fail(built.error().message);
        own = std::move(built).value();
        candidates = own;
      }
      eval::RunRecord record;
      record.result =
          eval::score_sequence(*sequence, candidates, parameters, cache, pool, frame_options);
      for (const auto& c : candidates) record.candidate_ids.push_back(c.id);
      record.picture = eval::alignment_picture(*sequence, record.result, parameters);
      const auto& scored = record.result;
      std::fprintf(stderr,
                   "%s [%d/%d] %s: %s%s article %s, grasp error %.3f m, %zu states, %.1f s\n",
                   setting.c_str(), run + 1, args.runs, sequence->garment_id.c_str(),
                   scored.failure.empty() ? "" : "FAILED: ", scored.failure.c_str(),
                   scored.article_correct ? "right" : "wrong", scored.grasp_error_m,
                   scored.contour.states, scored.estimator_wall_s);
      out.runs.push_back(std::move(record));
    }
    results.push_back(std::move(out));
  }
  const std::string command =
      cat("unfurl-eval disambiguation --candidates ", args.candidates, " --garments ",
          args.garments, " --runs ", args.runs, " --seed ", args.seed, " --regrasps ",
          args.regrasps, " --settings ", args.settings,
          args.second_grasp == "lowest-point"
              ? std::string()
              : cat(" --second-grasp ", args.second_grasp, " --second-grasp-depth ",
                    args.second_grasp_depth_m),
          shake.cycles == 0 ? std::string(" --shake 0")
                            : cat(" --shake ", shake.cycles, " --shake-amplitude ",
                                  shake.amplitude_m, " --shake-frequency ", shake.frequency_hz),
          args.world_iterations == world::ClothParameters{}.solver_iterations
              ? std::string()
              : cat(" --world-iterations ", args.world_iterations),
          args.world_triangles == world::WorldGarmentOptions{}.target_triangles
              ? std::string()
              : cat(" --world-triangles ", args.world_triangles),
          args.estimator.empty() ? "" : cat(" --estimator ", args.estimator));
  auto written = eval::write_disambiguation_report(args.out, results, command, parameters_note);
  if (!written) return fail(written.error().message);
  std::fprintf(stderr, "report: %s/report.md\n", args.out.c_str());
  return 0;
}

int run_end_to_end(const Args& args, const std::string& command) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(args.garments, ec)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  if (ec) return fail(cat(args.garments, ": ", ec.message()));
  if (files.empty()) return fail(cat(args.garments, ": no garment files (*.yaml)"));
  std::sort(files.begin(), files.end());
  eval::EndToEndSetup setup;
  setup.bin_dir = std::filesystem::absolute(args.bin).string();
  setup.firmware_dir = std::filesystem::absolute(args.firmware).string();
  setup.candidates_dir = std::filesystem::absolute(args.candidates).string();
  setup.articles = args.articles;
  setup.tables_dir =
      std::filesystem::absolute(args.tables.empty() ? args.out + "/tables" : args.tables).string();
  setup.work_dir = std::filesystem::absolute(args.out + "/runs").string();
  std::vector<eval::EndToEndRun> runs;
  for (int k = 0; k < args.runs; ++k) {
    const std::string& file = files[static_cast<size_t>(k) % files.size()];
    const std::uint64_t seed = args.seed + static_cast<std::uint64_t>(k);
    std::cerr << "run " << k + 1 << "/" << args.runs << ": " << file << " seed " << seed << "\n";
    auto run = eval::run_end_to_end(
        setup, file, seed, [](const std::string& line) { std::cerr << "  " << line << "\n"; });
    if (!run) return fail(run.error().message);
    runs.push_back(std::move(*run));
    // After every run, so a long evaluation always has a current report.
    if (auto s = eval::write_end_to_end_report(args.out, runs, command); !s)
      return fail(s.error().message);
  }
  int successes = 0;
  for (const auto& r : runs) successes += r.success() ? 1 : 0;
  std::cout << successes << "/" << runs.size() << " runs reached the desired configuration; "
            << args.out << "/report.md\n";
  return 0;
}

int run_grasp_error(const Args& args) {
  auto spec = garment::load_garment(args.garment);
  if (!spec) return fail(spec.error().message);
  auto mesh = garment::build_garment_mesh_near(*spec, 300);
  if (!mesh) return fail(cat(args.garment, ": ", mesh.error().message));
  auto held = eval::read_held_points(args.truth);
  if (!held) return fail(held.error().message);
  if ((*held)[0].empty() || (*held)[1].empty()) {
    return fail(cat(args.truth, ": a gripper held nothing then (left ", (*held)[0].size(),
                    " points, right ", (*held)[1].size(), ")"));
  }
  const int n = mesh->mesh.vertex_count();
  for (const std::string& text : args.states) {
    int left = -1, right = -1;
    char extra = 0;
    if (std::sscanf(text.c_str(), "%d,%d%c", &left, &right, &extra) != 2 || left < 0 || right < 0 ||
        left >= n || right >= n || left == right) {
      return fail(cat("--state ", text, ": not two distinct vertex ids of ", spec->id,
                      "'s mesh (0..", n - 1, ") as LEFT,RIGHT"));
    }
    const eval::GraspError e =
        eval::grasp_error(*mesh, left, right, (*held)[0].front(), (*held)[1].front());
    std::printf("(%d, %d): %.1f cm from what the world held (%.1f cm without symmetries)\n", left,
                right, e.best_m * 100, e.direct_m * 100);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  unfurl::keep_freed_heap_memory();  // many predicted contours: core/allocator.hpp
  CLI::App app{"unfurl-eval: the paper's experiments in the simulated world"};
  app.require_subcommand(1);
  Args args;
  auto* dis = app.add_subcommand("disambiguation", "§VII-B, Table I: identify article and grasp");
  dis->add_option("--candidates", args.candidates, "candidate garments (directory)");
  dis->add_option("--garments", args.garments, "garments the world holds (directory)");
  dis->add_option("--runs", args.runs, "world runs")->check(CLI::PositiveNumber);
  dis->add_option("--seed", args.seed, "seed of the first run");
  dis->add_option("--out", args.out, "report directory");
  dis->add_option("--jobs", args.jobs, "worlds run in parallel")->check(CLI::Range(1, 16));
  dis->add_option("--settings", args.settings, "comma-separated: correct,variants,all");
  dis->add_option("--regrasps", args.regrasps, "lowest-point regrasps before the spread")
      ->check(CLI::Range(0, 10));
  dis->add_option("--second-grasp", args.second_grasp,
                  "after the lowest-point spread: nothing more (lowest-point, the paper's), or "
                  "unfurld's release and below-holder grasp and spread, the right gripper closing "
                  "under the holder (below-holder, as unfurld does) or at the cloth's edge "
                  "(below-holder-edge), or at the hang's extreme on the right gripper's side "
                  "(side-extreme)")
      ->check(CLI::IsMember({"lowest-point", "below-holder", "below-holder-edge", "side-extreme"}))
      ->capture_default_str();
  dis->add_option("--second-grasp-depth", args.second_grasp_depth_m,
                  "how far below the holder the below-holder grasp takes the cloth (m; "
                  "unfurld.yaml's hang.second_grasp_depth_m)")
      ->check(CLI::Range(0.05, 1.5))
      ->capture_default_str();
  dis->add_option("--shake", args.shake_cycles,
                  "the holder shakes each one-gripper hang up and down this many cycles before "
                  "it settles (beyond the paper; 0: the paper's hang; default: as unfurld.yaml's "
                  "hang.shake_cycles for --hang unfurld)")
      ->check(CLI::Range(0, 20));
  dis->add_option("--shake-amplitude", args.shake_amplitude_m,
                  "the shake's amplitude (m; default: hang.shake_amplitude_m)")
      ->check(CLI::Range(0.005, 0.3));
  dis->add_option("--shake-frequency", args.shake_frequency_hz,
                  "the shake's frequency (Hz; default: hang.shake_frequency_hz)")
      ->check(CLI::Range(0.2, 10.0));
  dis->add_option("--world-iterations", args.world_iterations,
                  "MuJoCo's CG iterations per step in the world (it rarely stops earlier)")
      ->check(CLI::Range(5, 500))
      ->capture_default_str();
  dis->add_option("--world-triangles", args.world_triangles,
                  "triangles of the world's mesh of each garment (two-sided); its spheres, and so "
                  "each layer of cloth, are two thirds of an edge thick")
      ->check(CLI::Range(100, 4000))
      ->capture_default_str();
  dis->add_option("--tables", args.tables,
                  "cache directory of the hanging tables and the views' pair simulations");
  dis->add_option("--record", args.record,
                  "also write each run's observations (DIR/<garment>-<seed>/observations.json, "
                  "replayable with unfurl-identify)");
  dis->add_option("--estimator", args.estimator,
                  "fitted parameters (firmware-config/estimator.yaml); without: placeholders");
  dis->add_option("--calibration", args.calibration, "camera calibration (YAML)");
  dis->add_option("--hang", args.hang,
                  "where the world hangs the garment and the head looks: unfurld (the daemon's "
                  "hang, from --daemon-config) or beside-table")
      ->capture_default_str();
  dis->add_option("--daemon-config", args.daemon_config, "unfurld.yaml, for --hang unfurld")
      ->capture_default_str();
  dis->add_option("--robot", args.robot, "robot model (YAML): the head that carries the cameras");
  auto* e2e = app.add_subcommand("end-to-end", "§VII-C, Table II: unfurld against fresh worlds");
  e2e->add_option("--garments", args.garments, "garments the world holds (directory)");
  e2e->add_option("--candidates", args.candidates, "the candidate catalogue `start` names");
  e2e->add_option("--article", args.articles, "candidate ids (default: every one there)");
  e2e->add_option("--runs", args.runs, "runs")->check(CLI::PositiveNumber);
  e2e->add_option("--seed", args.seed, "seed of the first run");
  e2e->add_option("--out", args.out, "report directory (runs/ below it keeps every run's logs)");
  e2e->add_option("--tables", args.tables, "table cache shared by the runs (default OUT/tables)");
  e2e->add_option("--bin", args.bin, "where unfurl-world and unfurld are");
  e2e->add_option("--firmware", args.firmware,
                  "pr2.yaml, camera.yaml, planner.yaml, estimator.yaml");
  auto* err = app.add_subcommand("grasp-error", "grasp states against a world truth file");
  err->add_option("--garment", args.garment, "the garment file (YAML)")->required();
  err->add_option("--truth", args.truth, "truth.json or truth-at-identify.json of a run")
      ->required();
  err->add_option("--state", args.states, "LEFT,RIGHT vertex ids (repeatable)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // 2: usage (README's exit statuses)
  }
  if (dis->parsed()) return run_disambiguation(args);
  if (err->parsed()) return run_grasp_error(args);
  if (e2e->parsed()) {
    std::string command = "unfurl-eval";
    for (int i = 1; i < argc; ++i) command += cat(" ", argv[i]);
    return run_end_to_end(args, command);
  }
  return 2;
}
