# Child's t-shirt, 8 years (size 128).
id: tshirt_child_8y
type: short_sleeve_shirt
measurements:
  chest_width_m: 0.39
  body_length_m: 0.50
  sleeve_length_m: 0.14
desired: [left_shoulder, right_shoulder]
material: cotton jersey
