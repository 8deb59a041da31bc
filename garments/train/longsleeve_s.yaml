# Women's long-sleeve top, size S.
id: longsleeve_s
type: long_sleeve_shirt
measurements:
  chest_width_m: 0.46
  body_length_m: 0.62
  sleeve_length_m: 0.58
desired: [left_shoulder, right_shoulder]
material: viscose jersey
