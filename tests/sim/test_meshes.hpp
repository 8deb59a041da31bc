// Meshes built by hand for solver tests, independent of the garment module's mesher.
#pragma once

#include "unfurl/garment/mesh.hpp"

namespace unfurl::sim::testing {

// A flat width × height rectangle in the x-y plane, nx × ny cells, two triangles each.
garment::Mesh flat_grid(double width_m, double height_m, int nx, int ny);

// The same rectangle as a closed two-sided "pillow": front and back sheets share the boundary
// vertices; interior vertices are duplicated (coincident in the rest shape). Vertex (i, j) of the
// front is id j·(nx+1)+i, as in flat_grid.
garment::Mesh two_sided_grid(double width_m, double height_m, int nx, int ny);

}  // namespace unfurl::sim::testing
