# Short-sleeve infant bodysuit, 6-9 months (size 74).
id: bodysuit_6m
type: infant_bodysuit
measurements:
  chest_width_m: 0.23
  body_length_m: 0.40
  sleeve_length_m: 0.08
desired: [left_shoulder, right_shoulder]
material: cotton rib
