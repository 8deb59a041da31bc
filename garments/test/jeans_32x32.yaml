# Men's straight jeans, W32 L32.
id: jeans_32x32
type: pants
measurements:
  waist_width_m: 0.41
  outseam_m: 1.06
  inseam_m: 0.81
desired: [left_waist, right_waist]
material: denim, 12 oz
