# Short-sleeve infant bodysuit, 3-6 months (size 68).
id: bodysuit_3m
type: infant_bodysuit
measurements:
  chest_width_m: 0.21
  body_length_m: 0.36
  sleeve_length_m: 0.07
desired: [left_shoulder, right_shoulder]
material: cotton interlock
