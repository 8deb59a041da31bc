# Long-sleeve crew-neck sweater, size L.
id: sweater_l
type: long_sleeve_shirt
measurements:
  chest_width_m: 0.56
  body_length_m: 0.70
  sleeve_length_m: 0.62
desired: [left_shoulder, right_shoulder]
material: cotton knit
