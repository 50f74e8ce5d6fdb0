// Private to shellik::content: turning an implicit surface (a signed distance
// field, negative inside) into a clean closed triangle mesh.
//
//   polygonize_tetrahedra  marching tetrahedra on a regular grid, every cube
//                          split into the six Kuhn tetrahedra (the split is
//                          the same in every cube, so neighbouring cubes agree
//                          on their shared faces). A tetrahedron has no
//                          ambiguous case, so the result is a closed
//                          2-manifold whenever the field is positive on the
//                          grid's boundary. Surface vertices are keyed by
//                          their grid edge, so they are shared, never
//                          duplicated. Triangles face the positive side.
//   remesh_isotropic       Botsch & Kobbelt's isotropic remeshing (2004):
//                          split long edges, collapse short ones (link
//                          condition, no flipped faces), flip edges towards
//                          valence 6, tangential relaxation, each vertex
//                          projected back onto the zero set. It removes
//                          marching tetrahedra's slivers and keeps the mesh
//                          manifold and oriented.
//
// Both are deterministic: the same field gives the same mesh, bit for bit.
#pragma once

#include <functional>
#include <vector>

#include "shellik/types.h"

namespace shellik::content::detail {

using ScalarField = std::function<double(const Vec3&)>;

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
};

// Samples `field` on the grid lo + h * (i, j, k) covering [lo, hi] and
// extracts its zero set. The field must be positive on the box's boundary.
TriangleMesh polygonize_tetrahedra(const ScalarField& field, const Vec3& lo, const Vec3& hi, double h);

// Moves `p` onto the zero set by Newton steps along the field's gradient
// (central differences with step `gradient_step`).
Vec3 project_to_surface(const ScalarField& field, const Vec3& p, double gradient_step);

// The field's gradient by central differences.
Vec3 field_gradient(const ScalarField& field, const Vec3& p, double step);

// Remeshes in place towards edges of `edge_length`; `iterations` rounds of
// split / collapse / flip / relax. Unused vertices are removed at the end.
void remesh_isotropic(const ScalarField& field, double edge_length, int iterations, TriangleMesh* mesh);

}  // namespace shellik::content::detail
