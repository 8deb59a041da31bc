#include "unfurl/estimate/view_picture.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "unfurl/align/dtw.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {
namespace {

cv::Point pixel(const Eigen::Vector2d& p) {
  return {int(std::lround(p.x())), int(std::lround(p.y()))};
}

void draw_polyline(cv::Mat3b& image, const vision::Contour& contour, const cv::Scalar& colour) {
  for (size_t k = 1; k < contour.size(); ++k) {
    cv::line(image, pixel(contour[k - 1]), pixel(contour[k]), colour, 2, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat3b draw_view_alignment(const cv::Mat3b& frame, const vision::Contour& observed,
                              const vision::Contour& predicted,
                              const align::FeatureWeights& weights) {
  cv::Mat3b image = frame.clone();
  if (!predicted.empty() && !observed.empty()) {
    const auto a = align::compute_features(predicted, weights);
    const auto b = align::compute_features(observed, weights);
    const auto alignment = align::dtw_align(a, b);
    for (size_t k = 0; k < alignment.path.size(); k += 4) {
      const auto [i, j] = alignment.path[k];
      cv::line(image, pixel(predicted[i]), pixel(observed[j]), cv::Scalar(0, 220, 255), 1,
               cv::LINE_AA);
    }
    draw_polyline(image, predicted, cv::Scalar(255, 0, 255));
  }
  draw_polyline(image, observed, cv::Scalar(0, 255, 0));
  return image;
}

Result<vision::Contour> cached_state_contour(const CandidateArticle& article,
                                             const GraspState& state, const TwoGripperView& view,
                                             PairSimulationCache& cache,
                                             const EstimatorParameters& parameters) {
  auto options = contour_options_for(view, parameters);
  if (!options) return options.error();
  const auto simulation = cache.find(article, state.first_vertex, state.second_vertex,
                                     cache.bucket_of(view.separation_m()));
  if (!simulation) return Error{"the state was not simulated at this view's separation"};
  if (simulation->status != sim::SolveStatus::optimal) {
    return Error{cat("the state's simulation is ", sim::to_string(simulation->status))};
  }
  return predict_state_contour(article, state, *simulation, view, *options);
}

}  // namespace unfurl::estimate
