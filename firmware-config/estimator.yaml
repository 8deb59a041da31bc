# Maximum-likelihood fit on the training garments in the world (never the test set).
# Regenerate: unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2 --hang unfurld --daemon-config firmware-config/unfurld.yaml
# lambda and its outlier fraction from 81 lowest-point transitions (log-likelihood -163.5786892)
# mu, sigma_h, the wide part and the height outlier fraction from 81 heights (log-likelihood 46.52121506; without the wide part 41.68445882)
# f, d for decisions from 27 views among the training articles: log P(right | view) summed -106.8672304, the likeliest state right in 8 at the fitted weights (from the weight fit's f, d on the kept states: -106.8687337, 8)
# feature weights for decisions (position 1, first derivative 0, second derivative 6979.249489) from 72 settings on the views' likeliest states: log P(right | view) summed -105.9814541, right in 8 (the defaults: -114.0006135, 9); over all states at the defaults -115.0565871, 9
# 0 world runs failed, 0 observations skipped.
# height.requires_stereo added by hand (2026-12-22, fifteenth session): the fit above also took readings from the single camera alone; a refit leaves those out.
format: unfurl-estimator-1
training_set: [bodysuit_3m, chinos_30x30, infant_pants_12m, longsleeve_s, pencil_skirt, shorts_l, tea_towel, tshirt_child_8y, tshirt_xl]
fitted_by: "unfurl-fit --train garments/train --runs 27 --seed 7 --regrasps 2 --hang unfurld --daemon-config firmware-config/unfurld.yaml"
lambda_per_m: 106.862
lowest_point_outlier_fraction: 0.173766
height:
  mu_m: -0.0339654
  sigma_h_m: 0.0304431
  outlier_fraction: 0.0438536
  outlier_range_m: 2
  wide_fraction: 0.60662
  wide_sigma_m: 0.161591
  requires_stereo: true
contour:
  uniform_cost: 9170.06
  decay_per_cost: 0.000549838
  points: 100
  dtw_band: -1
  weights:
    position: 1
    first_derivative: 0
    second_derivative: 6979.25
