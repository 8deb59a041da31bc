#include "unfurl/eval/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/candidate_catalogue.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/vision/render.hpp"

namespace unfurl::eval {
namespace {

using nlohmann::json;

const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kMapColour(200, 40, 200);      // magenta: the estimate
const cv::Scalar kTruthColour(40, 160, 40);     // green: what the world held
const cv::Scalar kDesiredColour(220, 120, 30);  // blue: the desired pair
const cv::Scalar kEndColour(30, 140, 240);      // orange: held at the end
const cv::Scalar kStepColours[] = {{60, 60, 200}, {40, 170, 200}, {160, 110, 40}, {120, 60, 160}};

std::string centimetres(double metres) {
  return std::isfinite(metres) ? cat(std::round(metres * 1000) / 10, " cm") : std::string("-");
}

// "12 (right_waist)" or "12" (the plan record's vertex names) → 12; −1 when not a number.
int leading_vertex(const json& value) {
  if (value.is_number_integer()) return value.get<int>();
  if (!value.is_string()) return -1;
  const std::string s = value.get<std::string>();
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  return end == s.c_str() ? -1 : static_cast<int>(v);
}

std::string vertex_name(const garment::GarmentMesh& mesh, int vertex) {
  for (const auto& [name, id] : mesh.landmarks) {
    if (id == vertex) return name;
  }
  return cat("v", vertex);
}

// The rest shape fitted into a picture: metres → pixels, +y up.
class RestShapeCanvas {
 public:
  RestShapeCanvas(const garment::GarmentMesh& mesh, const std::string& caption)
      : image_(520, 640, cv::Vec3b(255, 255, 255)) {
    const Eigen::Vector2d lo = mesh.rest_uv_m.rowwise().minCoeff();
    const Eigen::Vector2d hi = mesh.rest_uv_m.rowwise().maxCoeff();
    const double usable_w = image_.cols - 2 * kMargin_px, usable_h = image_.rows - 2 * kMargin_px;
    scale_ = std::min(usable_w / std::max(hi.x() - lo.x(), 1e-3),
                      usable_h / std::max(hi.y() - lo.y(), 1e-3));
    origin_ = {kMargin_px + (usable_w - scale_ * (hi.x() - lo.x())) / 2 - scale_ * lo.x(),
               kMargin_px + (usable_h - scale_ * (hi.y() - lo.y())) / 2 + scale_ * hi.y()};
    for (const auto& t : mesh.mesh.triangles) {
      cv::Point corners[3];
      for (int k = 0; k < 3; ++k) corners[k] = pixel(mesh.rest_uv_m.col(t[k]));
      cv::fillConvexPoly(image_, corners, 3, cv::Scalar(228, 228, 228), cv::LINE_AA);
      cv::polylines(image_, std::vector<cv::Point>(corners, corners + 3), true,
                    cv::Scalar(190, 190, 190), 1, cv::LINE_AA);
    }
    cv::putText(image_, caption, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, cv::LINE_AA);
  }
  cv::Point pixel(const Eigen::Vector2d& uv_m) const {
    return {static_cast<int>(std::lround(origin_.x() + scale_ * uv_m.x())),
            static_cast<int>(std::lround(origin_.y() - scale_ * uv_m.y()))};
  }
  void mark(const Eigen::Vector2d& uv_m, const cv::Scalar& colour, const std::string& label,
            int radius_px = 7) {
    const cv::Point p = pixel(uv_m);
    cv::circle(image_, p, radius_px, colour, 2, cv::LINE_AA);
    if (!label.empty()) {
      // Right of the mark, or left of it where the label would run off the picture.
      const int width_px = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.42, 1, nullptr).width;
      const int x =
          p.x + radius_px + 3 + width_px < image_.cols ? radius_px + 3 : -radius_px - 3 - width_px;
      cv::putText(image_, label, p + cv::Point(x, -radius_px + 2 + 14 * labels_at(p)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.42, colour, 1, cv::LINE_AA);
    }
  }
  void link(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m, const cv::Scalar& colour,
            const std::string& label) {
    const cv::Point a = pixel(a_m), b = pixel(b_m);
    cv::line(image_, a, b, colour, 2, cv::LINE_AA);
    cv::putText(image_, label, (a + b) / 2 + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                colour, 1, cv::LINE_AA);
  }
  // A legend line at the bottom, `row` counted from the bottom.
  void legend(int row, const cv::Scalar& colour, const std::string& text) {
    const int y = image_.rows - 12 - 18 * row;
    cv::circle(image_, {18, y - 4}, 6, colour, 2, cv::LINE_AA);
    cv::putText(image_, text, {32, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, cv::LINE_AA);
  }
  const cv::Mat3b& image() const { return image_; }

 private:
  static constexpr double kMargin_px = 60;
  // Labels at the same spot stack downwards instead of overprinting.
  int labels_at(const cv::Point& p) {
    int& n = labelled_[{p.x / 12, p.y / 12}];
    return n++;
  }
  cv::Mat3b image_;
  double scale_ = 1;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  std::map<std::pair<int, int>, int> labelled_;
};

using Meshes = std::map<std::string, garment::GarmentMesh>;

std::string state_name(const Meshes& meshes, const std::string& article, int first, int second) {
  const auto it = meshes.find(article);
  const auto name = [&](int v) {
    return it == meshes.end() ? cat("v", v) : vertex_name(it->second, v);
  };
  return second < 0 ? cat(article, ": ", name(first))
                    : cat(article, ": ", name(first), " + ", name(second));
}

// The articles' marginal and the top grasp states of one belief record as bars.
cv::Mat3b belief_picture(const json& belief, const Meshes& meshes, const std::string& caption) {
  std::vector<std::pair<std::string, double>> articles, states;
  if (belief.contains("articles") && belief["articles"].is_object()) {
    for (const auto& [id, p] : belief["articles"].items()) {
      if (p.is_number()) articles.emplace_back(id, p.get<double>());
    }
  }
  std::sort(articles.begin(), articles.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  if (belief.contains("top") && belief["top"].is_array()) {
    for (const json& s : belief["top"]) {
      if (!s.is_object()) continue;
      states.emplace_back(state_name(meshes, s.value("article", "?"), s.value("first_vertex", -1),
                                     s.value("second_vertex", -1)),
                          s.value("probability", 0.0));
    }
  }
  constexpr int kRow_px = 22, kLabel_px = 330, kBar_px = 420;
  const int rows = static_cast<int>(articles.size() + states.size()) + 4;
  cv::Mat3b image(rows * kRow_px + 20, kLabel_px + kBar_px + 90, cv::Vec3b(255, 255, 255));
  int y = 24;
  cv::putText(image, caption, {10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, cv::LINE_AA);
  const auto bars = [&](const std::string& heading,
                        const std::vector<std::pair<std::string, double>>& items, double full,
                        const cv::Scalar& colour) {
    y += kRow_px + 6;
    cv::putText(image, heading, {10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.48, kInk, 1, cv::LINE_AA);
    for (const auto& [label, p] : items) {
      y += kRow_px;
      cv::putText(image, label, {20, y}, cv::FONT_HERSHEY_SIMPLEX, 0.42, kInk, 1, cv::LINE_AA);
      const int w = static_cast<int>(std::lround(kBar_px * std::clamp(p / full, 0.0, 1.0)));
      cv::rectangle(image, cv::Rect(kLabel_px, y - 13, std::max(w, 1), 15), colour, cv::FILLED);
      cv::putText(image, cat(std::round(p * 1000) / 1000), {kLabel_px + w + 6, y},
                  cv::FONT_HERSHEY_SIMPLEX, 0.42, kInk, 1, cv::LINE_AA);
    }
  };
  bars("articles (marginal)", articles, 1.0, cv::Scalar(200, 150, 60));
  const double top = states.empty() ? 1.0 : std::max(states.front().second, 1e-12);
  bars("grasp states (most probable; bars relative to the first)", states, top,
       cv::Scalar(180, 80, 180));
  return image;
}

struct Row {
  double t_s = 0;
  std::string state, what, pictures;
};

void mark_held(RestShapeCanvas& canvas, const std::array<std::vector<Eigen::Vector2d>, 2>& held,
               const cv::Scalar& colour, const std::string& what) {
  for (int g = 0; g < 2; ++g) {
    for (size_t i = 0; i < held[g].size(); ++i) {
      canvas.mark(held[g][i], colour, i == 0 ? cat(what, " ", g == 0 ? "left" : "right") : "", 4);
    }
  }
}

}  // namespace

Status write_run_report(const std::string& dir, const EndToEndRun& run,
                        const std::string& candidates_dir, const std::string& command,
                        const std::string& see_also) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{cat(dir, ": cannot create: ", ec.message())};
  // Pictures of an earlier report in the same directory would read as this run's.
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".png" &&
        (name.starts_with("belief-") || name.starts_with("unfurld-") || name == "estimate.png" ||
         name == "plan.png" || name == "truth.png")) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
  std::vector<json> lines;
  std::string record_problem;
  if (run.record_path.empty()) {
    record_problem = "no run started, so there is no run record";
  } else if (std::ifstream in(run.record_path); !in) {
    record_problem = cat(run.record_path, ": cannot open");
  } else {
    std::string text;
    for (int number = 1; std::getline(in, text); ++number) {
      json line = json::parse(text, nullptr, false);
      if (line.is_discarded() || !line.is_object()) {
        record_problem = cat(run.record_path, ":", number, ": not a JSON object (skipped)");
        continue;
      }
      lines.push_back(std::move(line));
    }
  }

  // The meshes of the articles the run considered, as the estimator built them (its vertex ids).
  Meshes meshes;
  std::vector<std::string> articles;
  for (const json& line : lines) {
    if (line.value("type", "") != "belief" || !line["data"].contains("articles")) continue;
    for (const auto& [id, p] : line["data"]["articles"].items()) {
      if (std::find(articles.begin(), articles.end(), id) == articles.end()) articles.push_back(id);
    }
    break;
  }
  if (articles.empty()) articles.push_back(run.garment_id);
  if (auto specs = daemon::load_candidates(candidates_dir, articles); specs) {
    for (const auto& spec : *specs) {
      if (auto mesh = garment::build_garment_mesh_near(spec, 300); mesh)
        meshes.emplace(spec.id, std::move(*mesh));
    }
  }

  std::vector<Row> rows;
  std::vector<std::string> problems;
  // A picture that cannot be written is said under "Problems", and the report goes on.
  const auto write_picture = [&](const std::string& name, const cv::Mat& image) {
    const Status written = vision::write_png(dir + "/" + name, image);
    if (!written) problems.push_back(written.error().message);
    return written.ok();
  };
  int beliefs = 0;
  std::optional<json> plan;
  for (const json& line : lines) {
    const std::string type = line.value("type", "");
    const json& data = line.contains("data") ? line["data"] : json::object();
    const double t_s = line.value("t_s", 0.0);
    if (type == "state") {
      rows.push_back({t_s, data.value("state", "?"), "entered", ""});
    } else if (type == "observation" || type == "plan") {
      const double took_s = data.value("took_s", 0.0);
      // A step that failed records its error instead of a summary.
      rows.push_back({t_s, data.value("state", "?"),
                      data.contains("error") ? cat("failed: ", data.value("error", ""))
                                             : cat(data.value("summary", ""), " (",
                                                   std::round(took_s * 10) / 10, " s)"),
                      ""});
      if (type == "plan" && data.contains("observation")) plan = data["observation"];
    } else if (type == "end") {
      rows.push_back(
          {t_s, "end", cat(data.value("result", "?"), " ", data.value("reason", "")), ""});
    } else if (type == "belief") {
      ++beliefs;
      const std::string name = cat("belief-", beliefs, ".png");
      const std::string phase = data.value("phase", "");
      const cv::Mat3b picture = belief_picture(
          data, meshes,
          cat("belief ", beliefs, " at ", std::round(t_s * 10) / 10, " s (",
              phase == "two_grippers" ? "both grippers hold" : "one gripper holds", "), entropy ",
              std::round(data.value("entropy_nats", 0.0) * 100) / 100, " nats"));
      if (!write_picture(name, picture)) continue;
      if (rows.empty()) rows.push_back({t_s, "", "belief", ""});
      rows.back().pictures += cat("![belief ", beliefs, "](", name, ") ");
    }
  }

  // The estimate and the plan on the identified article's rest shape, beside the truth.
  std::string estimate_section, plan_section;
  const auto identified = meshes.find(run.identified_article);
  if (identified != meshes.end() && run.map_vertices[0] >= 0 && run.map_vertices[1] >= 0 &&
      run.map_vertices[0] < identified->second.mesh.vertex_count() &&
      run.map_vertices[1] < identified->second.mesh.vertex_count()) {
    const garment::GarmentMesh& mesh = identified->second;
    RestShapeCanvas canvas(mesh, cat(mesh.id, ": the estimate at Identify"));
    const auto uv = [&](int v) -> Eigen::Vector2d { return mesh.rest_uv_m.col(v); };
    canvas.mark(uv(run.map_vertices[0]), kMapColour,
                cat("MAP left: ", vertex_name(mesh, run.map_vertices[0])));
    canvas.mark(uv(run.map_vertices[1]), kMapColour,
                cat("MAP right: ", vertex_name(mesh, run.map_vertices[1])));
    canvas.legend(0, kMapColour, "the estimator's MAP grasp state");
    if (run.article_correct) {
      mark_held(canvas, run.held_at_identify_uv_m, kTruthColour, "held");
      canvas.legend(1, kTruthColour, "what the world's grippers held (truth)");
    }
    if (write_picture("estimate.png", canvas.image())) {
      estimate_section = "![the estimate](estimate.png)\n";
    }
  }
  // A wrong article: what was really held, on the true article's rest shape.
  const auto true_article = meshes.find(run.garment_id);
  if (!run.article_correct && true_article != meshes.end() &&
      !run.held_at_identify_uv_m[0].empty()) {
    RestShapeCanvas canvas(true_article->second,
                           cat(run.garment_id, " (the truth): what the grippers held"));
    mark_held(canvas, run.held_at_identify_uv_m, kTruthColour, "held");
    canvas.legend(0, kTruthColour, "what the world's grippers held as the run entered Plan");
    if (write_picture("truth.png", canvas.image())) {
      estimate_section += cat("\nThe article is wrong; what the world held, on `", run.garment_id,
                              "`:\n\n![the truth](truth.png)\n");
    }
  }
  if (identified != meshes.end() && plan && plan->contains("steps")) {
    const garment::GarmentMesh& mesh = identified->second;
    const auto uv = [&](int v) -> std::optional<Eigen::Vector2d> {
      if (v < 0 || v >= mesh.mesh.vertex_count()) return std::nullopt;
      return Eigen::Vector2d(mesh.rest_uv_m.col(v));
    };
    RestShapeCanvas canvas(mesh, cat(mesh.id, ": the plan (each step's pair) and the end"));
    const auto pair_link = [&](const json& pair, const cv::Scalar& colour,
                               const std::string& label) {
      if (!pair.is_array() || pair.size() != 2) return;
      const auto a = uv(leading_vertex(pair[0])), b = uv(leading_vertex(pair[1]));
      if (a && b) canvas.link(*a, *b, colour, label);
    };
    pair_link(plan->value("start", json()), kMapColour, "start");
    int k = 0;
    for (const json& step : (*plan)["steps"]) {
      pair_link(step.value("to", json()), kStepColours[k % 4], cat(k + 1));
      ++k;
    }
    canvas.mark(mesh.rest_uv_m.col(mesh.desired[0]), kDesiredColour,
                vertex_name(mesh, mesh.desired[0]), 10);
    canvas.mark(mesh.rest_uv_m.col(mesh.desired[1]), kDesiredColour,
                vertex_name(mesh, mesh.desired[1]), 10);
    canvas.legend(0, kDesiredColour, "the desired pair");
    if (run.article_correct) {
      mark_held(canvas, run.held_at_end_uv_m, kEndColour, "end");
      canvas.legend(1, kEndColour, "what the world's grippers held at the end (truth)");
    }
    if (write_picture("plan.png", canvas.image())) {
      plan_section = cat("The estimated start (magenta) and each step's grasp pair, numbered, on ",
                         mesh.id, "'s rest shape:\n\n![the plan](plan.png)\n");
    }
  }

  // The daemon's own pictures of the run (reconfigure steps), copied beside the report.
  std::string daemon_pictures;
  if (!run.record_path.empty()) {
    const std::filesystem::path pictures =
        std::filesystem::path(run.record_path).replace_extension("");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(pictures, ec)) {
      if (entry.path().extension() == ".png") files.push_back(entry.path());
    }
    // In the order unfurld wrote them: the run's story.
    const auto written = [](const std::filesystem::path& p) {
      std::error_code e;
      return std::filesystem::last_write_time(p, e);
    };
    std::sort(files.begin(), files.end(), [&](const auto& a, const auto& b) {
      return std::pair(written(a), a) < std::pair(written(b), b);
    });
    for (const auto& file : files) {
      const std::string name = "unfurld-" + file.filename().string();
      auto bytes = read_file(file.string());
      if (!bytes) {
        problems.push_back(bytes.error().message);
        continue;
      }
      if (auto s = write_file_atomic(dir + "/" + name, *bytes); !s) {
        problems.push_back(s.error().message);
        continue;
      }
      daemon_pictures += cat("- `", file.filename().string(), "`\n\n  ![", name, "](", name, ")\n");
    }
  }

  std::string md =
      cat("# unfurl demo: ", run.garment_id, " (world seed ", run.seed, ")\n\n`", command, "`\n\n");
  md += cat(
      "A crumpled `", run.garment_id,
      "` in the MuJoCo world (`unfurl-world serve`: its own cloth engine, camera noise, imperfect "
      "grasps) and `unfurld` on its loopback bus, driven over the control socket as an operator "
      "would. The daemon sees only camera frames and drive reports; the truth is read here.\n\n");
  md +=
      cat("| result | last state | identified | grasp error at Identify | plan steps | "
          "goal error at the end | run time |\n|---|---|---|---|---|---|---|\n| **",
          run.success() ? "reached the desired configuration" : run.result, "** | ", run.reached,
          " | ", run.identified_article.empty() ? "-" : run.identified_article, " | ",
          centimetres(run.grasp_error_m), " | ",
          run.plan_steps < 0 ? std::string("-") : cat(run.plan_steps), " | ",
          centimetres(run.goal_error_m), " | ", std::round(run.duration_s), " s |\n\n");
  if (!run.reason.empty()) md += cat("Why it ended: ", run.reason, "\n\n");
  if (!run.cause.empty()) md += cat("Cause (Table II's classes): **", run.cause, "**\n\n");
  if (!record_problem.empty()) md += cat("Run record: ", record_problem, "\n\n");
  md +=
      "## Timeline (the run record)\n\n| t (s) | state | what happened | belief after |\n"
      "|---|---|---|---|\n";
  for (const Row& r : rows) {
    std::string what = r.what;
    for (char& c : what) {
      if (c == '|' || c == '\n') c = ' ';
    }
    md += cat("| ", std::round(r.t_s * 10) / 10, " | ", r.state, " | ", what, " | ", r.pictures,
              " |\n");
  }
  if (!estimate_section.empty()) {
    md +=
        cat("\n## The estimate\n\nThe MAP grasp state (magenta) on the identified article's "
            "rest shape and, when the article is right, the points the world's grippers held "
            "(green): error ",
            centimetres(run.grasp_error_m), " (the paper's test: both within 5 cm).\n\n",
            estimate_section);
  }
  if (!plan_section.empty()) md += cat("\n## The plan\n\n", plan_section);
  if (!run.steps.empty()) {
    md += cat(
        "\n## Each step against the truth\n\nWhat each reconfigure step left in the grippers, "
        "from the world's truth after it: the pair the step meant to take and the state unfurld's "
        "held-state match fitted best to the hang (the same when none fitted better), each "
        "against the points really held (up to symmetries; the paper's test: both within 5 "
        "cm).\n\n| attempt | step | pair meant | its error | best fit of the hang | its error "
        "|\n|---|---|---|---|---|---|\n");
    for (const StepAgainstTruth& s : run.steps) {
      md += cat("| ", s.attempt, " | ", s.step, " | (", s.meant[0], ", ", s.meant[1], ") | ",
                centimetres(s.meant_error_m), " | (", s.best[0], ", ", s.best[1], ") | ",
                centimetres(s.best_error_m), " |\n");
    }
  }
  if (!daemon_pictures.empty()) {
    md +=
        cat("\n## unfurld's pictures, in the order it took them\n\nThe camera's views (the heap "
            "at the pick-up, both eyes at each lowest point caught, the two-point view with the "
            "MAP state's predicted contour and the DTW correspondences, each reconfigure "
            "step's), and the belief over the garment after each observation:\n\n",
            daemon_pictures);
  }
  if (!problems.empty()) {
    md += "\n## Problems writing this report\n\n";
    for (const auto& p : problems) md += cat("- ", p, "\n");
  }
  if (!see_also.empty()) md += cat("\nSee also: [", see_also, "](", see_also, ")\n");
  md += cat("\nEverything of the run (logs, the world's truth, the run record): `", run.dir, "`\n");
  return write_file_atomic(dir + "/report.md", md);
}

}  // namespace unfurl::eval
