# Maximum-likelihood fit on the training garments in the world (never the test set).
# Regenerate: unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2 --hang unfurld --daemon-config firmware-config/unfurld.yaml
# lambda and its outlier fraction from 81 lowest-point transitions (log-likelihood -172.7825618)
# mu, sigma_h, the wide part and the height outlier fraction from 81 heights (log-likelihood 42.91189413; without the wide part 36.18183748)
# f, d for decisions from 26 views among the training articles: log P(right | view) summed -89.81414901, the likeliest state right in 9 at the fitted weights (with the weight fit's f 7890.241931, d 0.0006978305849: -89.83071113, 9)
# feature weights for decisions (position 1, first derivative 5, second derivative 6400) from 76 settings on the views' likeliest states: log P(right | view) summed -89.01321504, right in 9 (the defaults: -98.39418748, 8); over all states at the defaults -99.47252143, 8
# 0 world runs failed, 0 observations skipped.
format: unfurl-estimator-1
training_set: [bodysuit_3m, chinos_30x30, infant_pants_12m, longsleeve_s, pencil_skirt, shorts_l, tea_towel, tshirt_child_8y, tshirt_xl]
fitted_by: "unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2 --hang unfurld --daemon-config firmware-config/unfurld.yaml"
lambda_per_m: 94.0301
lowest_point_outlier_fraction: 0.172229
height:
  mu_m: -0.0292715
  sigma_h_m: 0.0426102
  outlier_fraction: 0.036439
  outlier_range_m: 2
  wide_fraction: 0.520395
  wide_sigma_m: 0.19226
  requires_stereo: true
contour:
  uniform_cost: 7994.06
  decay_per_cost: 0.000686932
  points: 100
  dtw_band: -1
  weights:
    position: 1
    first_derivative: 5
    second_derivative: 6400
