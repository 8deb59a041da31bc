// The flat outline of a garment from its three measurements (§VII-A: "an appropriate cloth
// model is generated"): a simple polygon in metres, the garment lying flat face up, y up with the
// neck or waist at the top and the bottom edge at y = 0, symmetric about x = 0. "left" is the
// −x side. The proportions that three measurements leave open (neck width, armhole depth, leg
// opening, ...) are fixed fractions documented in docs/garments.md and in outline.cpp.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::garment {

struct Outline {
  std::vector<Eigen::Vector2d> polygon_m;  // counter-clockwise, not closed (last != first)
  std::map<std::string, int> landmarks;    // name → index into polygon_m

  double area_m2() const;
};

// Fails, naming spec.source and the measurement, when the proportions cannot make a garment of
// the type (an inseam as long as the outseam, a sleeve too short to leave the body, ...) or the
// polygon would not be simple. Never adjusts a measurement.
Result<Outline> make_outline(const GarmentSpec& spec);

// Checks that `polygon_m` is a simple, counter-clockwise polygon with at least three vertices and
// no two vertices closer than `min_vertex_gap_m`; the message starts with `context`.
Status check_simple_polygon(const std::vector<Eigen::Vector2d>& polygon_m,
                            const std::string& context, double min_vertex_gap_m = 1e-3);

}  // namespace unfurl::garment
