#include "unfurl/estimate/belief_picture.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/vision/render.hpp"

namespace unfurl::estimate {

Eigen::VectorXd held_probability(const Belief& belief, int article) {
  const int states = belief.state_count(article);
  int vertices = 0;
  for (int s = 0; s < states; ++s) {
    const GraspState g = belief.grasp_state(article, s);
    vertices = std::max({vertices, g.first_vertex + 1, g.second_vertex + 1});
  }
  Eigen::VectorXd held = Eigen::VectorXd::Zero(vertices);
  double mass = 0;
  for (int s = 0; s < states; ++s) mass += belief.probability(article, s);
  if (mass <= 0) return held;
  for (int s = 0; s < states; ++s) {
    const double p = belief.probability(article, s) / mass;
    const GraspState g = belief.grasp_state(article, s);
    if (g.first_vertex >= 0) held[g.first_vertex] += p;
    if (g.second_vertex >= 0) held[g.second_vertex] += p;
  }
  return held;
}

cv::Mat3b draw_held_probability(const Belief& belief, const CandidateArticle& candidate,
                                int article, const std::string& caption, int width_px,
                                int height_px) {
  if (!candidate.garment) {
    cv::Mat3b blank(height_px, width_px, cv::Vec3b(255, 255, 255));
    cv::putText(blank, caption + " (no garment mesh)", {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    return blank;
  }
  const auto& mesh = candidate.garment->mesh;
  Eigen::VectorXd held = Eigen::VectorXd::Zero(mesh.vertex_count());
  const Eigen::VectorXd from_belief = held_probability(belief, article);
  held.head(std::min<Eigen::Index>(from_belief.size(), held.size())) =
      from_belief.head(std::min<Eigen::Index>(from_belief.size(), held.size()));
  const cv::Mat map = vision::render_value_map(mesh.rest_m, mesh.triangles, held, {}, caption,
                                               "P(held)", width_px, height_px);
  if (map.channels() == 3) return map;
  cv::Mat3b colour;
  cv::cvtColor(map, colour, cv::COLOR_GRAY2BGR);
  return colour;
}

}  // namespace unfurl::estimate
