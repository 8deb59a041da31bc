# Maximum-likelihood fit on the training garments in the world (never the test set).
# Regenerate: unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2
# lambda and its outlier fraction from 81 lowest-point transitions (log-likelihood -138.4400597)
# mu, sigma_h and the height outlier fraction from 81 heights (log-likelihood 59.3245704); f, d from 27 true-state DTW costs (log-likelihood -233.3891873)
# Feature weights are not fitted (the defaults of align/contour_features.hpp).
# 0 world runs failed, 0 observations skipped.
format: unfurl-estimator-1
training_set: [bodysuit_3m, chinos_30x30, infant_pants_12m, longsleeve_s, pencil_skirt, shorts_l, tea_towel, tshirt_child_8y, tshirt_xl]
fitted_by: "unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2"
lambda_per_m: 104.58
lowest_point_outlier_fraction: 0.124326
height:
  mu_m: -0.00802194
  sigma_h_m: 0.0673783
  outlier_fraction: 0.135589
  outlier_range_m: 2
contour:
  uniform_cost: 2883.76
  decay_per_cost: 0.000777576
  points: 100
  dtw_band: -1
  weights:
    position: 1
    first_derivative: 10
    second_derivative: 50
