#include "unfurl/garment/outline.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "unfurl/core/strings.hpp"

namespace unfurl::garment {

namespace {

using Eigen::Vector2d;

// Builds a polygon counter-clockwise; named points become landmarks.
class PolygonBuilder {
 public:
  void add(const Vector2d& point) { outline_.polygon_m.push_back(point); }
  void add(const Vector2d& point, const std::string& landmark) {
    outline_.landmarks[landmark] = static_cast<int>(outline_.polygon_m.size());
    add(point);
  }
  Outline take() { return std::move(outline_); }

 private:
  Outline outline_;
};

Vector2d mirror(const Vector2d& p) {
  return {-p.x(), p.y()};
}

std::string fmt(double metres) {
  return cat(std::round(metres * 1e4) / 1e4);
}

// Proportions of shirts and the infant bodysuit, as fractions of chest_width_m (W) — what the
// three tape measurements leave open, chosen from flat-measurement size charts (adult t-shirt
// W = 0.52: neck 0.19, shoulders 0.45, armhole depth 0.23, sleeve opening 0.18).
struct ShirtProportions {
  double neck_width = 0.36;      // high point of shoulder to high point of shoulder
  double neck_drop = 0.05;       // centre of the (back) neckline below the high points
  double shoulder_width = 0.86;  // shoulder seam to shoulder seam
  double shoulder_drop = 0.08;   // shoulder seam below the high point of shoulder
  double armhole_depth = 0.45;   // armpit below the high point of shoulder
  double cuff_width = 0.34;      // sleeve opening, lying flat
  double sleeve_angle_deg = 30;  // top edge of the sleeve below horizontal, lying flat
  double max_sleeve = 0.6;       // a short sleeve ends above the elbow
  double min_body_below_armpit = 0.1;
};

ShirtProportions shirt_proportions(GarmentType type) {
  ShirtProportions p;
  if (type == GarmentType::long_sleeve_shirt) {
    p.cuff_width = 0.2;
    p.sleeve_angle_deg = 45;
    p.max_sleeve = 1.6;  // longer than any arm
  }
  return p;
}

// Shirts (§VII-A's short- and long-sleeve shirts) and the bodysuit: body, two sleeves, a shallow
// neckline. The right half is built and mirrored. The sleeve's top edge runs from the shoulder
// seam for sleeve_length_m; its end is perpendicular to it; the cuff landmark is the end's outer
// corner (the one on the top edge, farthest from the body).
Result<Outline> shirt_outline(const GarmentSpec& spec) {
  const double w = spec.measurement_m("chest_width_m");
  const double length = spec.measurement_m("body_length_m");
  const double sleeve = spec.measurement_m("sleeve_length_m");
  const bool bodysuit = spec.type == GarmentType::infant_bodysuit;
  const ShirtProportions p = shirt_proportions(spec.type);
  const std::string& src = spec.source;

  const double armpit_y = length - p.armhole_depth * w;
  // The bodysuit's side seams end where the leg openings start, above the crotch flap.
  const double hem_y = bodysuit ? 0.22 * length : 0.0;
  if (armpit_y - hem_y < p.min_body_below_armpit * w) {
    return Error{cat(src, ": measurements.body_length_m: ", fmt(length),
                     " m leaves no body below the armpits (needs more than ",
                     fmt((p.armhole_depth + p.min_body_below_armpit) * w / (bodysuit ? 0.78 : 1)),
                     " m for chest_width_m ", fmt(w), ")")};
  }
  if (length > 3.0 * w) {
    return Error{cat(src, ": measurements.body_length_m: ", fmt(length),
                     " m is more than three times chest_width_m ", fmt(w),
                     "; that is not a shirt's outline")};
  }
  const double angle = p.sleeve_angle_deg * std::numbers::pi / 180;
  const Vector2d along(std::cos(angle), -std::sin(angle));    // sleeve axis, right side
  const Vector2d across(-std::sin(angle), -std::cos(angle));  // cuff edge, towards the body
  const Vector2d high_point(p.neck_width * w / 2, length);
  const Vector2d shoulder(p.shoulder_width * w / 2, length - p.shoulder_drop * w);
  const Vector2d armpit(w / 2, armpit_y);
  const Vector2d cuff = shoulder + sleeve * along;
  const Vector2d cuff_under = cuff + p.cuff_width * w * across;
  // The sleeve end's lower corner must lie outside the body, else the sleeve never leaves it.
  const double min_sleeve =
      (w / 2 - shoulder.x() + p.cuff_width * w * std::sin(angle)) / std::cos(angle);
  if (cuff_under.x() <= w / 2 + 1e-3) {
    return Error{cat(src, ": measurements.sleeve_length_m: ", fmt(sleeve),
                     " m is too short for chest_width_m ", fmt(w),
                     ": the sleeve would end inside the body (needs more than ", fmt(min_sleeve),
                     " m)")};
  }
  if (sleeve > p.max_sleeve * w) {
    return Error{cat(src, ": measurements.sleeve_length_m: ", fmt(sleeve), " m is longer than ",
                     fmt(p.max_sleeve * w), " m (", p.max_sleeve, " × chest_width_m) for a ",
                     to_string(spec.type))};
  }

  // The right half from the bottom up to the collar, each point with its landmark side name
  // ("hem" → right_hem); the left half is its mirror image in reverse.
  std::vector<std::pair<Vector2d, std::string>> right_half;
  if (bodysuit) {
    // Crotch flap at the bottom, leg openings as concave quarter-ellipses up to the side seams.
    const double flap = 0.36 * w;
    right_half.push_back({{flap / 2, 0}, ""});
    for (int k = 1; k <= 3; ++k) {
      const double t = k * std::numbers::pi / 8;
      right_half.push_back({{w / 2 - (w / 2 - flap / 2) * std::cos(t), hem_y * std::sin(t)}, ""});
    }
  }
  const double drop = p.neck_drop * w;
  right_half.insert(right_half.end(), {{{w / 2, hem_y}, "hem"},
                                       {armpit, "armpit"},
                                       {cuff_under, ""},
                                       {cuff, "cuff"},
                                       {shoulder, "shoulder"},
                                       {high_point, ""},
                                       // Halfway round the elliptical neckline.
                                       {{high_point.x() * std::cos(std::numbers::pi / 4),
                                         length - drop * std::sin(std::numbers::pi / 4)},
                                        ""}});
  PolygonBuilder b;
  if (bodysuit) b.add({0, 0}, "crotch");
  for (const auto& [point, name] : right_half) {
    name.empty() ? b.add(point) : b.add(point, "right_" + name);
  }
  b.add({0, length - drop}, "neck");
  for (auto it = right_half.rbegin(); it != right_half.rend(); ++it) {
    it->second.empty() ? b.add(mirror(it->first)) : b.add(mirror(it->first), "left_" + it->second);
  }
  return b.take();
}

// Proportions of pants, as fractions of waist_width_m (w): flat hip width 1.2 w (jeans: waist
// 0.41, hips 0.50), leg opening 0.48 w; infants have relatively wider legs and hips.
struct PantsProportions {
  double hip_half = 0.6;      // outer side of each leg from the centre
  double leg_opening = 0.48;  // each leg's opening, lying flat
  double min_rise = 0.3;      // crotch at least this far below the waist
  double max_rise = 1.5;
};

// Pants (§VII-A): waist band at the top, two legs; the outer side runs straight down from the
// hip (at crotch height) to the outer cuff corner, the inner side from the inner cuff corner to
// the crotch. inseam_m is the inner side's length, outseam_m the outer side's (waist corner, hip,
// cuff).
Result<Outline> pants_outline(const GarmentSpec& spec) {
  const double w = spec.measurement_m("waist_width_m");
  const double outseam = spec.measurement_m("outseam_m");
  const double inseam = spec.measurement_m("inseam_m");
  PantsProportions p;
  if (spec.type == GarmentType::infant_pants) {
    p.hip_half = 0.62;
    p.leg_opening = 0.5;
  }
  const std::string& src = spec.source;
  if (inseam >= outseam) {
    return Error{cat(src, ": measurements.inseam_m: ", fmt(inseam),
                     " m must be shorter than outseam_m ", fmt(outseam),
                     " m (the crotch is below the waist)")};
  }
  const double hip_x = p.hip_half * w;
  const double inner_cuff_x = hip_x - p.leg_opening * w;
  if (inseam <= inner_cuff_x + 0.02) {
    return Error{cat(src, ": measurements.inseam_m: ", fmt(inseam), " m is too short to make ",
                     "legs for waist_width_m ", fmt(w))};
  }
  const double crotch_y = std::sqrt(inseam * inseam - inner_cuff_x * inner_cuff_x);
  const double waist_inset = hip_x - w / 2;  // the hip is wider than the waist
  const double upper_outseam = outseam - crotch_y;
  const double rise = upper_outseam > waist_inset
                          ? std::sqrt(upper_outseam * upper_outseam - waist_inset * waist_inset)
                          : 0.0;
  if (rise < p.min_rise * w) {
    return Error{cat(src, ": measurements.inseam_m: ", fmt(inseam), " m with outseam_m ",
                     fmt(outseam), " m leaves a rise of ", fmt(rise), " m; a ",
                     to_string(spec.type), " with waist_width_m ", fmt(w), " needs at least ",
                     fmt(p.min_rise * w), " m between waist and crotch")};
  }
  if (rise > p.max_rise * w) {
    return Error{cat(src, ": measurements.outseam_m: ", fmt(outseam), " m with inseam_m ",
                     fmt(inseam), " m puts the crotch ", fmt(rise),
                     " m below the waist, more than ", p.max_rise, " × waist_width_m ", fmt(w))};
  }
  const double top_y = crotch_y + rise;
  PolygonBuilder b;
  b.add({hip_x, 0}, "right_cuff");
  b.add({hip_x, crotch_y});
  b.add({w / 2, top_y}, "right_waist");
  b.add({-w / 2, top_y}, "left_waist");
  b.add({-hip_x, crotch_y});
  b.add({-hip_x, 0}, "left_cuff");
  b.add({-inner_cuff_x, 0});
  b.add({0, crotch_y}, "crotch");
  b.add({inner_cuff_x, 0});
  return b.take();
}

// A skirt lying flat is a trapezoid: waist band at the top, hem at the bottom, length_m down the
// centre.
Result<Outline> skirt_outline(const GarmentSpec& spec) {
  const double waist = spec.measurement_m("waist_width_m");
  const double hem = spec.measurement_m("hem_width_m");
  const double length = spec.measurement_m("length_m");
  const std::string& src = spec.source;
  if (hem < waist) {
    return Error{cat(src, ": measurements.hem_width_m: ", fmt(hem),
                     " m is narrower than waist_width_m ", fmt(waist),
                     " m; the hem has to pass over the hips")};
  }
  if ((hem - waist) / 2 > length) {
    return Error{cat(src, ": measurements.hem_width_m: ", fmt(hem), " m flares more than 45° ",
                     "over length_m ", fmt(length), " m from waist_width_m ", fmt(waist),
                     " m; a flat trapezoid cannot model that skirt")};
  }
  PolygonBuilder b;
  b.add({hem / 2, 0}, "right_hem");
  b.add({waist / 2, length}, "right_waist");
  b.add({-waist / 2, length}, "left_waist");
  b.add({-hem / 2, 0}, "left_hem");
  return b.take();
}

Result<Outline> towel_outline(const GarmentSpec& spec) {
  const double width = spec.measurement_m("width_m");
  const double length = spec.measurement_m("length_m");
  PolygonBuilder b;
  b.add({width / 2, 0}, "bottom_right");
  b.add({width / 2, length}, "top_right");
  b.add({-width / 2, length}, "top_left");
  b.add({-width / 2, 0}, "bottom_left");
  return b.take();
}

double cross(const Vector2d& a, const Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Proper or touching intersection of closed segments ab and cd.
bool segments_intersect(const Vector2d& a, const Vector2d& b, const Vector2d& c,
                        const Vector2d& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  auto on_segment = [](const Vector2d& p, const Vector2d& q, const Vector2d& r) {
    return std::abs(cross(q - p, r - p)) < 1e-12 && r.x() >= std::min(p.x(), q.x()) - 1e-12 &&
           r.x() <= std::max(p.x(), q.x()) + 1e-12 && r.y() >= std::min(p.y(), q.y()) - 1e-12 &&
           r.y() <= std::max(p.y(), q.y()) + 1e-12;
  };
  return on_segment(a, b, c) || on_segment(a, b, d) || on_segment(c, d, a) || on_segment(c, d, b);
}

double signed_area(const std::vector<Vector2d>& polygon) {
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    twice += cross(polygon[i], polygon[(i + 1) % polygon.size()]);
  }
  return twice / 2;
}

}  // namespace

double Outline::area_m2() const {
  return signed_area(polygon_m);
}

Status check_simple_polygon(const std::vector<Eigen::Vector2d>& polygon_m,
                            const std::string& context, double min_vertex_gap_m) {
  const size_t n = polygon_m.size();
  if (n < 3) return Error{cat(context, ": outline has fewer than three vertices")};
  for (size_t i = 0; i < n; ++i) {
    if (!polygon_m[i].allFinite())
      return Error{cat(context, ": outline vertex ", i, " is not finite")};
    for (size_t j = i + 1; j < n; ++j) {
      if ((polygon_m[i] - polygon_m[j]).norm() < min_vertex_gap_m) {
        return Error{cat(context, ": outline vertices ", i, " and ", j, " are closer than ",
                         min_vertex_gap_m, " m")};
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) continue;
      if (segments_intersect(polygon_m[i], polygon_m[(i + 1) % n], polygon_m[j],
                             polygon_m[(j + 1) % n])) {
        return Error{cat(context, ": outline edges ", i, " and ", j, " intersect")};
      }
    }
  }
  if (signed_area(polygon_m) <= 0) {
    return Error{cat(context, ": outline is not counter-clockwise")};
  }
  return {};
}

Result<Outline> make_outline(const GarmentSpec& spec) {
  Result<Outline> outline = Error{};
  switch (spec.type) {
    case GarmentType::towel:
      outline = towel_outline(spec);
      break;
    case GarmentType::short_sleeve_shirt:
    case GarmentType::long_sleeve_shirt:
    case GarmentType::infant_bodysuit:
      outline = shirt_outline(spec);
      break;
    case GarmentType::pants:
    case GarmentType::infant_pants:
      outline = pants_outline(spec);
      break;
    case GarmentType::skirt:
      outline = skirt_outline(spec);
      break;
  }
  if (!outline) return outline;
  // The per-type checks above catch what a measurement can get wrong; this is the backstop.
  if (auto status = check_simple_polygon(outline->polygon_m, cat(spec.source, ": measurements"));
      !status) {
    return Error{cat(status.error().message, " with these proportions")};
  }
  for (const auto& name : landmark_names(spec.type)) {
    if (!outline->landmarks.count(name)) {
      throw std::logic_error(cat("outline of ", to_string(spec.type), " lacks landmark ", name));
    }
  }
  return outline;
}

}  // namespace unfurl::garment
