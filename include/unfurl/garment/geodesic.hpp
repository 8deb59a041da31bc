// Geodesic distances on a garment's surface, used by the planner's graspability test (§VI: a
// vertex is graspable when no vertex geodesically farther than d₁ lies within d₂ of it).
//
// geodesic_* are exact shortest paths over the triangles (CGAL Surface_mesh_shortest_path, Xin
// and Wang's algorithm), built from the mesh's combinatorics only, so the coincident front and
// back sheets of a flat two-sided mesh are distinct surfaces joined at the outline: a path from a
// front point to the back goes round the edge. edge_graph_distances is Dijkstra along edges, an
// upper bound kept for comparison (it overestimates any path that crosses a triangle).
//
// Cost: one sequence tree per source, roughly O(N log N) to O(N²) each; the all-pairs matrix is
// computed once per article (seconds for a few hundred vertices) and is deterministic whatever
// the pool size.
#pragma once

#include <Eigen/Core>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/garment/mesh.hpp"

namespace unfurl::garment {

// Distances from vertex `source` to every vertex, metres. Fails when the mesh is not an oriented
// manifold triangle surface (an edge in more than two triangles, inconsistent winding) or
// `source` is out of range.
Result<Eigen::VectorXd> geodesic_distances_from(const Mesh& mesh, int source);

// The dense N×N matrix, symmetric with a zero diagonal. Row i is computed from source i; the
// result is (D + Dᵀ)/2 after checking that D and Dᵀ agree to 1e-6 m (an error otherwise).
// `pool` (may be null) spreads the sources over its workers.
Result<Eigen::MatrixXd> geodesic_distances(const Mesh& mesh, ThreadPool* pool = nullptr);

// Dijkstra on the edge graph (edge length = rest-shape Euclidean length), N×N.
Eigen::MatrixXd edge_graph_distances(const Mesh& mesh);

}  // namespace unfurl::garment
