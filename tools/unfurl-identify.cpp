// unfurl-identify: replays a recorded observation sequence (unfurl-eval --record, or a run of the
// daemon) through the estimator and prints the posterior.
//
//   unfurl-identify --candidates garments/test [more dirs or .yaml files]
//       --observations DIR/observations.json [--top 5] [--json] [--png OUT.png]
//       [--estimator firmware-config/estimator.yaml] [--tables DIR] [--triangles 300]
//       [--state ARTICLE:LEFT,RIGHT]
//
// --png draws the two-gripper view with the observed contour, the MAP state's predicted contour
// and the DTW correspondences (the paper's Figs. 5–6) beside the belief over the MAP article's
// outline: per vertex, the probability that a gripper holds it.
// --state asks about one grasp state (an evaluation report's truth, say): its probability, its
// rank, and its contour's DTW cost beside the MAP's; --png then draws that state instead.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "unfurl/align/dtw.hpp"
#include "unfurl/core/allocator.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/belief_picture.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/estimate/estimator_config.hpp"
#include "unfurl/estimate/view_picture.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/vision/render.hpp"

namespace {

using namespace unfurl;

int fail(const std::string& message) {
  std::cerr << "unfurl-identify: " << message << "\n";
  return 1;
}

// The landmark of the article nearest (in the rest shape) to vertex v, and how far.
std::string nearest_landmark(const garment::GarmentMesh& mesh, int v) {
  std::string best = "?";
  double best_m = 1e9;
  for (const auto& [name, id] : mesh.landmarks) {
    const double d = (mesh.rest_uv_m.col(id) - mesh.rest_uv_m.col(v)).norm();
    if (d < best_m) best_m = d, best = name;
  }
  char text[96];
  std::snprintf(text, sizeof text, "%s +%.0f cm", best.c_str(), best_m * 100);
  return text;
}

// --state ARTICLE:LEFT,RIGHT (vertex ids of the candidate's mesh; RIGHT -1 for one gripper).
struct AskedState {
  std::string article;
  estimate::GraspState grasp;
};

Result<AskedState> parse_state(const std::string& text) {
  const auto colon = text.rfind(':');
  const auto comma = text.find(',', colon == std::string::npos ? 0 : colon);
  int left = 0, right = 0;
  if (colon == std::string::npos || colon == 0 || comma == std::string::npos ||
      std::sscanf(text.c_str() + colon + 1, "%d", &left) != 1 ||
      std::sscanf(text.c_str() + comma + 1, "%d", &right) != 1 || left < 0 || right < -1) {
    return Error{cat("--state: '", text,
                     "' is not ARTICLE:LEFT,RIGHT (vertex ids, RIGHT -1 for one gripper)")};
  }
  return AskedState{text.substr(0, colon), {left, right}};
}

}  // namespace

int main(int argc, char** argv) {
  unfurl::keep_freed_heap_memory();  // many predicted contours: core/allocator.hpp
  CLI::App app{"unfurl-identify: the posterior over (article, grasp state) of a recorded run"};
  std::vector<std::string> candidate_paths{"garments/test"};
  std::string observations, png, estimator_path, tables, state_text;
  int top = 5, triangles = 300;
  bool json = false;
  app.add_option("--candidates", candidate_paths, "garment directories or .yaml files");
  app.add_option("--observations", observations, "observations.json")->required();
  app.add_option("--top", top, "grasp states to list")->check(CLI::Range(1, 1000));
  app.add_flag("--json", json, "machine-readable output");
  app.add_option("--png", png, "picture: contour alignment and belief over the outline");
  app.add_option("--estimator", estimator_path, "fitted parameters (estimator.yaml)");
  app.add_option("--tables", tables,
                 "cache directory of the hanging tables and the views' pair simulations");
  app.add_option("--state", state_text,
                 "ARTICLE:LEFT,RIGHT: that grasp state's probability, rank and contour cost; --png "
                 "draws it");
  app.add_option("--triangles", triangles, "candidate meshes' size (the paper's: ~300)")
      ->check(CLI::Range(20, 5000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // 2: usage (README's exit statuses)
  }

  std::optional<AskedState> asked;
  if (!state_text.empty()) {
    auto parsed = parse_state(state_text);
    if (!parsed) {
      std::cerr << "unfurl-identify: " << parsed.error().message << "\n";
      return 2;
    }
    asked = *parsed;
  }
  std::vector<garment::GarmentSpec> specs;
  for (const auto& path : candidate_paths) {
    if (std::filesystem::is_directory(path)) {
      auto dir = garment::load_garment_dir(path);
      if (!dir) return fail(dir.error().message);
      specs.insert(specs.end(), dir->begin(), dir->end());
    } else {
      auto spec = garment::load_garment(path);
      if (!spec) return fail(spec.error().message);
      specs.push_back(std::move(spec).value());
    }
  }
  if (specs.empty()) return fail("--candidates: no garments");
  if (asked && std::none_of(specs.begin(), specs.end(), [&](const garment::GarmentSpec& spec) {
        return spec.id == asked->article;
      })) {
    return fail(cat("--state: ", asked->article, " is not among the candidates"));
  }
  estimate::EstimatorParameters parameters;
  if (!estimator_path.empty()) {
    auto config = estimate::load_estimator_config(estimator_path);
    if (!config) return fail(config.error().message);
    parameters = config->parameters;
  }
  auto sequence = eval::read_observations(observations);
  if (!sequence) return fail(sequence.error().message);

  ThreadPool pool(2);
  estimate::CandidateOptions options;
  options.table_cache_dir = tables;
  options.target_triangles = triangles;
  auto candidates = estimate::build_candidates(specs, pool, options);
  if (!candidates) return fail(candidates.error().message);
  estimate::PairSimulationCache cache(0.01, tables);
  estimate::Estimator estimator(*candidates, parameters, cache, pool);
  auto replayed = eval::replay(*sequence, estimator);
  if (!replayed) return fail(cat(observations, ": ", replayed.error().message));

  const estimate::Belief& belief = estimator.belief();
  const auto marginal = belief.article_marginal();
  const auto best = belief.map_of_likeliest_article();
  const auto states = belief.top_k(top);
  const auto describe = [&](const estimate::StateProbability& s) {
    const auto& mesh = *(*candidates)[s.article].garment;
    nlohmann::json state{{"article", (*candidates)[s.article].id},
                         {"probability", s.probability},
                         {"left_vertex", s.grasp.first_vertex},
                         {"left_near", nearest_landmark(mesh, s.grasp.first_vertex)}};
    if (s.grasp.second_vertex >= 0) {
      state["right_vertex"] = s.grasp.second_vertex;
      state["right_near"] = nearest_landmark(mesh, s.grasp.second_vertex);
    }
    return state;
  };
  // A state's contour cost in the view (as the contour update scored it), when it was scored.
  const auto& view = estimator.last_view();
  const auto contour_cost = [&](int article, const estimate::GraspState& grasp) -> nlohmann::json {
    if (!view || grasp.second_vertex < 0) return nullptr;
    auto predicted = estimate::cached_state_contour((*candidates)[size_t(article)], grasp, *view,
                                                    cache, parameters);
    if (!predicted) return predicted.error().message;
    align::DtwOptions dtw;
    dtw.band = parameters.dtw_band;
    return align::dtw_cost(align::compute_features(*predicted, parameters.feature_weights),
                           align::compute_features(view->observed_px, parameters.feature_weights),
                           dtw);
  };
  nlohmann::json out{{"map", describe(best)}, {"entropy_nats", belief.entropy_nats()}};
  out["map"]["contour_cost"] = contour_cost(best.article, best.grasp);
  std::optional<estimate::StateProbability> asked_state;
  if (asked) {
    int article = -1;
    for (size_t a = 0; a < candidates->size(); ++a) {
      if ((*candidates)[a].id == asked->article) article = int(a);
    }
    estimate::StateProbability found{article, -1, asked->grasp, 0.0};
    for (int k = 0; k < belief.state_count(article); ++k) {
      const estimate::GraspState g = belief.grasp_state(article, k);
      if (g.first_vertex == asked->grasp.first_vertex &&
          g.second_vertex == asked->grasp.second_vertex) {
        found.state = k;
        found.probability = belief.probability(article, k);
      }
    }
    // Rank 1 is the likeliest; states with equal probability share the better rank.
    size_t above = 0;
    for (int a = 0; a < belief.article_count(); ++a) {
      for (const double lp : belief.log_probabilities(a)) {
        above += std::exp(lp) > found.probability ? 1 : 0;
      }
    }
    nlohmann::json state = describe(found);
    state["rank"] = above + 1;
    state["in_belief"] = found.state >= 0;
    state["contour_cost"] = contour_cost(article, asked->grasp);
    out["state"] = state;
    asked_state = found;
  }
  out["articles"] = nlohmann::json::object();
  for (size_t a = 0; a < candidates->size(); ++a)
    out["articles"][(*candidates)[a].id] = marginal[a];
  out["top"] = nlohmann::json::array();
  for (const auto& s : states) out["top"].push_back(describe(s));
  out["heights_m"] = estimator.heights_m();
  if (replayed->contour) {
    out["contour"] = {{"states", replayed->contour->states},
                      {"simulations", replayed->contour->simulated},
                      {"separation_m", replayed->contour->separation_m},
                      {"wall_ms", replayed->contour->wall_ms}};
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("MAP: %s, left %s, right %s (P = %.3f)\n",
                out["map"]["article"].get<std::string>().c_str(),
                out["map"]["left_near"].get<std::string>().c_str(),
                out["map"].value("right_near", std::string("-")).c_str(), best.probability);
    std::printf("articles:");
    for (size_t a = 0; a < candidates->size(); ++a) {
      std::printf(" %s %.3f", (*candidates)[a].id.c_str(), marginal[a]);
    }
    std::printf("\nentropy %.2f nats; top %d:\n", belief.entropy_nats(), top);
    for (const auto& s : out["top"]) {
      std::printf("  %.4f %s: left %s, right %s\n", s["probability"].get<double>(),
                  s["article"].get<std::string>().c_str(),
                  s["left_near"].get<std::string>().c_str(),
                  s.value("right_near", std::string("-")).c_str());
    }
    const auto cost_text = [](const nlohmann::json& cost) {
      return cost.is_number()   ? cat(cost.get<double>())
             : cost.is_string() ? cost.get<std::string>()
                                : std::string("-");
    };
    std::printf("MAP contour cost: %s\n", cost_text(out["map"]["contour_cost"]).c_str());
    if (out.contains("state")) {
      const auto& st = out["state"];
      std::printf("state %s: P = %.3g, rank %zu%s, contour cost %s\n", state_text.c_str(),
                  st["probability"].get<double>(), st["rank"].get<size_t>(),
                  st["in_belief"].get<bool>() ? "" : " (not in the belief)",
                  cost_text(st["contour_cost"]).c_str());
    }
  }

  if (!png.empty()) {
    const estimate::StateProbability& drawn = asked_state ? *asked_state : best;
    const auto& article = (*candidates)[size_t(drawn.article)];
    cv::Mat3b left;
    if (view) {
      auto predicted =
          estimate::cached_state_contour(article, drawn.grasp, *view, cache, parameters);
      left = estimate::draw_view_alignment(sequence->steps.back().frame, view->observed_px,
                                           predicted ? *predicted : vision::Contour{},
                                           parameters.feature_weights);
    } else {
      left = sequence->steps.back().frame.clone();
    }
    const cv::Mat3b right = estimate::draw_held_probability(
        belief, article, drawn.article, cat("P(held) over ", article.id), left.cols, left.rows);
    cv::Mat3b both;
    cv::hconcat(left, right, both);
    if (auto s = vision::write_png(png, both); !s) return fail(s.error().message);
  }
  return 0;
}
