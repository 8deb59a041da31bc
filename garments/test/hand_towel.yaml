# Terry hand towel.
id: hand_towel
type: towel
measurements:
  width_m: 0.50
  length_m: 0.90
desired: [top_left, top_right]
material: cotton terry
