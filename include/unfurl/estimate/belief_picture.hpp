// The belief over the garment: for one article, the probability that each of its vertices is
// held (a state's probability counted at every vertex it holds, given the article), drawn over
// the article's rest shape as a colour map. unfurld saves one after every observation;
// unfurl-identify draws it beside the view.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"

namespace unfurl::estimate {

// Per vertex of `article` (index into the belief's articles), P(the vertex is held | article):
// sums to 1 while one gripper holds, to 2 while two do. Zero everywhere when the article has
// no mass.
Eigen::VectorXd held_probability(const Belief& belief, int article);

// held_probability over `candidate`'s rest shape (vision::render_value_map), captioned.
cv::Mat3b draw_held_probability(const Belief& belief, const CandidateArticle& candidate,
                                int article, const std::string& caption, int width_px = 640,
                                int height_px = 480);

}  // namespace unfurl::estimate
