# Maximum-likelihood fit on the training garments in the world (never the test set).
# Regenerate: unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2 --hang unfurld --daemon-config firmware-config/unfurld.yaml
# lambda and its outlier fraction from 81 lowest-point transitions (log-likelihood -170.1389841)
# mu, sigma_h, the wide part and the height outlier fraction from 81 heights (log-likelihood 44.02524076; without the wide part 35.78637126)
# f, d for decisions from 26 views among the training articles: log P(right | view) summed -88.28630112, the likeliest state right in 9 at the fitted weights (with the weight fit's f 27.06447067, d 0.0009560239011: -88.28747109, 9)
# feature weights for decisions (position 1, first derivative 0.625, second derivative 3200) from 76 settings on the views' likeliest states: log P(right | view) summed -87.48838398, right in 9 (the defaults: -95.35811175, 8); over all states at the defaults -96.39348545, 8
# 0 world runs failed, 0 observations skipped.
format: unfurl-estimator-1
training_set: [bodysuit_3m, chinos_30x30, infant_pants_12m, longsleeve_s, pencil_skirt, shorts_l, tea_towel, tshirt_child_8y, tshirt_xl]
fitted_by: "unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2 --hang unfurld --daemon-config firmware-config/unfurld.yaml"
lambda_per_m: 100.989
lowest_point_outlier_fraction: 0.17005
height:
  mu_m: -0.0316337
  sigma_h_m: 0.0371451
  outlier_fraction: 1e-09
  outlier_range_m: 2
  wide_fraction: 0.604223
  wide_sigma_m: 0.20499
  requires_stereo: true
contour:
  uniform_cost: 0
  decay_per_cost: 0.000945335
  points: 100
  dtw_band: -1
  weights:
    position: 1
    first_derivative: 0.625
    second_derivative: 3200
