// Delaunay triangulation of a shape's points, as index triples.
//
// The mesh is computed once per reference (mean) shape and stored with the
// model; the piecewise-affine warp (piecewise_affine.hpp) reuses the same
// index triples for every target shape, so the triangles follow the points.
//
// Orientation convention: every triangle (a, b, c) has a positive signed
// area (b - a) x (c - a) > 0 in the shape's own (x, y) coordinates, i.e.
// counter-clockwise with x right and y up. On screen, where y points down,
// such a triangle looks clockwise.
//
// Thread safety: free functions; reentrant.
#pragma once

#include "hierface/shape/shape2d.hpp"

#include <array>
#include <vector>

namespace hf::shape {

using Triangle = std::array<int, 3>;  // row indices into a Shape2d
using Triangulation = std::vector<Triangle>;

// Twice the signed area of triangle t of s: (b - a) x (c - a).
// Requires the indices of t to be rows of s (unchecked).
double signedDoubleArea(const Shape2d& s, const Triangle& t);

// Delaunay triangulation of the rows of `points` (OpenCV Subdiv2D).
// Requires: at least 3 points, all finite, no two equal (also after rounding
// to float, the precision Subdiv2D works in); else hf::InvalidArgument naming
// the offending indices.
// Ensures: no triangle uses a Subdiv2D virtual vertex; every triangle has
// three distinct indices, positive signed area (see above) and is listed
// with its smallest index first; the list is sorted. Zero-area triangles
// (collinear points) are dropped, so all-collinear input gives an empty list.
// The mesh covers the convex hull except, at worst, near-flat hull slivers:
// Subdiv2D's outer virtual vertices are at a finite distance and can claim
// them (0.2 % of the hull area on the iBUG-68 mean).
Triangulation delaunay(const Shape2d& points);

}  // namespace hf::shape
