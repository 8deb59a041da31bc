# Maximum-likelihood fit on the training garments in the world (never the test set).
# Regenerate: unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2
# lambda from 81 lowest-point transitions (log-likelihood -215.9655983)
# mu, sigma_h from 81 heights; f, d from 27 true-state DTW costs (log-likelihood -236.8279159)
# Feature weights are not fitted (the defaults of align/contour_features.hpp).
# 0 world runs failed, 0 observations skipped.
format: unfurl-estimator-1
training_set: [bodysuit_3m, chinos_30x30, infant_pants_12m, longsleeve_s, pencil_skirt, shorts_l, tea_towel, tshirt_child_8y, tshirt_xl]
fitted_by: "unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2"
lambda_per_m: 30.1653
height:
  mu_m: -0.0564157
  sigma_h_m: 0.165512
contour:
  uniform_cost: 1913.65
  decay_per_cost: 0.00050787
  points: 100
  dtw_band: -1
  weights:
    position: 1
    first_derivative: 10
    second_derivative: 50
