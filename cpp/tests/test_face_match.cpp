// The k-shape exact solid's face matching (src/face_match.cpp) on families whose answer is known by construction:
// a box whose faces are its own planes, a face merged across two coplanar family faces, a duplicate face of fewer
// dimensions, faces that must fall back; and every kind of bad input named, not a crash.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "pip/face_match.hpp"

namespace {

// The box [0, 2] × [0, 1] × [0, 1]: vertex i at (2·bit0, bit1, bit2).
std::vector<double> box_vertices() {
  std::vector<double> v;
  for (int i = 0; i < 8; ++i) v.insert(v.end(), {2.0 * (i & 1), 1.0 * (i >> 1 & 1), 1.0 * (i >> 2 & 1)});
  return v;
}

// Its six faces, outward, as quads: -x, +x, -y, +y, -z, +z.
const std::vector<std::vector<int>> kBoxQuads = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                                 {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

struct Faces {
  std::vector<int> sizes, indices;
  void add(const std::vector<int>& loop) {
    sizes.push_back(static_cast<int>(loop.size()));
    indices.insert(indices.end(), loop.begin(), loop.end());
  }
};

// The box's quads, each split into two triangles (the solid), renumbered by `order` (solid vertex -> box vertex).
Faces triangles_of(const std::vector<std::vector<int>>& quads, const std::vector<int>& to_solid) {
  Faces f;
  for (const auto& q : quads) {
    f.add({to_solid[q[0]], to_solid[q[1]], to_solid[q[2]]});
    f.add({to_solid[q[0]], to_solid[q[2]], to_solid[q[3]]});
  }
  return f;
}

std::vector<int> dims_of(int faces, int value) { return std::vector<int>(2 * faces, value); }

TEST(FaceMatch, TrianglesOfABoxTakeTheQuadOfTheirPlane) {
  const std::vector<double> family_v = box_vertices();
  Faces family;
  for (const auto& q : kBoxQuads) family.add(q);
  const std::vector<int> to_solid = {5, 2, 7, 0, 3, 6, 1, 4};  // the solid's vertices in another order
  std::vector<double> solid_v(24);
  for (int i = 0; i < 8; ++i)
    for (int c = 0; c < 3; ++c) solid_v[3 * to_solid[i] + c] = family_v[3 * i + c];
  const Faces solid = triangles_of(kBoxQuads, to_solid);
  const std::vector<int> dims = dims_of(6, 2);
  const pip::FaceMatch m = pip::match_family_faces({solid_v, solid.sizes, solid.indices},
                                                   {family_v, family.sizes, family.indices}, dims);
  EXPECT_EQ(m.fallbacks, 0);
  for (int f = 0; f < 12; ++f) EXPECT_EQ(m.face_origins[f], f / 2) << "triangle " << f;
  for (int i = 0; i < 8; ++i) EXPECT_EQ(m.vertex_origins[to_solid[i]], i);
  for (size_t l = 0; l < solid.indices.size(); ++l)  // the family corner at the same vertex
    EXPECT_EQ(family.indices[m.corner_origins[l]], m.vertex_origins[solid.indices[l]]);
}

TEST(FaceMatch, AFaceMergedFromTwoFamilyFacesTakesTheOneAtItsInteriorPoint) {
  // The family's top face is cut at x = 1.4 into [0, 1.4] (face 5) and [1.4, 2] (face 6); the solid's top is one
  // quad, whose centroid (1, 0.5) lies in face 5 only.
  std::vector<double> family_v = box_vertices();
  family_v.insert(family_v.end(), {1.4, 0.0, 1.0, 1.4, 1.0, 1.0});  // vertices 8, 9
  Faces family;
  for (int q = 0; q < 5; ++q) family.add(kBoxQuads[q]);
  family.add({4, 8, 9, 6}), family.add({8, 5, 7, 9});
  Faces solid;
  for (const auto& q : kBoxQuads) solid.add(q);
  const std::vector<double> solid_v = box_vertices();
  const std::vector<int> dims = dims_of(7, 2);
  const pip::FaceMatch m = pip::match_family_faces({solid_v, solid.sizes, solid.indices},
                                                   {family_v, family.sizes, family.indices}, dims);
  EXPECT_EQ(m.fallbacks, 0);
  EXPECT_EQ(m.face_origins, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(m.vertex_origins[i], i);  // the top's x = 2 corners are found elsewhere
}

TEST(FaceMatch, OfTwoEqualFamilyFacesTheOneOfFewerDimensionsWins) {
  // Family face 6 is face 5 again, of dimensions (2, 0) where face 5 has (2, 1): a face ⊕ vertex keeps its looks
  // (a tie would go to face 5, the lower number).
  const std::vector<double> v = box_vertices();
  Faces family, solid;
  for (const auto& q : kBoxQuads) family.add(q), solid.add(q);
  family.add(kBoxQuads[5]);
  std::vector<int> dims = dims_of(7, 1);
  dims[10] = 2, dims[11] = 1, dims[12] = 2, dims[13] = 0;
  const pip::FaceMatch m = pip::match_family_faces({v, solid.sizes, solid.indices}, {v, family.sizes, family.indices},
                                                   dims);
  EXPECT_EQ(m.face_origins[5], 6);
  for (int f = 0; f < 5; ++f) EXPECT_EQ(m.face_origins[f], f);
}

TEST(FaceMatch, FacesInNoFamilyFaceFallBack) {
  // A triangle parallel to the top but 0.1 below it takes the top (the nearest parallel face); a triangle of no
  // area (collinear corners) has no normal and takes some face; both are counted.
  std::vector<double> v = box_vertices();
  v.insert(v.end(), {0.5, 0.2, 0.9, 1.5, 0.2, 0.9, 1.0, 0.8, 0.9, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0});
  Faces family, solid;
  for (const auto& q : kBoxQuads) family.add(q), solid.add(q);
  solid.add({8, 9, 10}), solid.add({11, 12, 13});
  const std::vector<int> dims = dims_of(6, 2);
  const pip::FaceMatch m = pip::match_family_faces({v, solid.sizes, solid.indices}, {v, family.sizes, family.indices},
                                                   dims);
  EXPECT_EQ(m.fallbacks, 2);
  EXPECT_EQ(m.face_origins[6], 5);
  EXPECT_GE(m.face_origins[7], 0);
  EXPECT_LT(m.face_origins[7], 6);
  for (int i = 8; i < 11; ++i) EXPECT_EQ(m.vertex_origins[i], -1);  // at no family vertex
}

TEST(FaceMatch, TheSameWithOneThreadAndWithMany) {
  // A box cut into 300 slabs along x, every slab face its own family face: enough faces for several threads.
  std::vector<double> v;
  Faces faces;
  const int n = 300;
  for (int i = 0; i <= n; ++i)
    for (int c = 0; c < 4; ++c) v.insert(v.end(), {2.0 * i / n, 1.0 * (c & 1), 1.0 * (c >> 1)});
  for (int i = 0; i < n; ++i) {
    const int a = 4 * i, b = 4 * (i + 1);
    faces.add({a, b, b + 2, a + 2}), faces.add({a + 1, a + 3, b + 3, b + 1});
    faces.add({a, a + 1, b + 1, b}), faces.add({a + 2, b + 2, b + 3, a + 3});
  }
  const std::vector<int> dims = dims_of(4 * n, 2);
  setenv("PIPCORE_THREADS", "1", 1);
  const pip::FaceMatch one = pip::match_family_faces({v, faces.sizes, faces.indices}, {v, faces.sizes, faces.indices},
                                                     dims);
  setenv("PIPCORE_THREADS", "4", 1);
  const pip::FaceMatch four = pip::match_family_faces({v, faces.sizes, faces.indices}, {v, faces.sizes, faces.indices},
                                                      dims);
  unsetenv("PIPCORE_THREADS");
  for (int f = 0; f < 4 * n; ++f) ASSERT_EQ(one.face_origins[f], f);
  EXPECT_EQ(one.corner_origins, four.corner_origins);
  EXPECT_EQ(one.face_origins, four.face_origins);
  EXPECT_EQ(one.vertex_origins, four.vertex_origins);
}

void expect_refused(const std::vector<double>& sv, const Faces& s, const std::vector<double>& fv, const Faces& f,
                    const std::vector<int>& dims, const std::string& words) {
  try {
    pip::match_family_faces({sv, s.sizes, s.indices}, {fv, f.sizes, f.indices}, dims);
    ADD_FAILURE() << "accepted; expected an error naming " << words;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(FaceMatch, BadInputIsNamed) {
  const std::vector<double> v = box_vertices();
  Faces box;
  for (const auto& q : kBoxQuads) box.add(q);
  const std::vector<int> dims = dims_of(6, 2);
  Faces short_sizes = box;
  short_sizes.sizes[0] = 3;
  expect_refused(v, short_sizes, v, box, dims, "face_sizes add up to");
  expect_refused(v, box, v, short_sizes, dims, "family face_sizes add up to");
  Faces out = box;
  out.indices[5] = 8;
  expect_refused(v, out, v, box, dims, "face_indices[5] = 8 is out of range");
  expect_refused(v, box, v, out, dims, "family face_indices[5] = 8");
  expect_refused(v, box, v, box, std::vector<int>(7, 2), "face_dims has 7 values");
  Faces edge = box;
  edge.add({0, 1});
  expect_refused(v, edge, v, box, dims, "solid face 6 has 2 corners");
  Faces flat;
  flat.add({0, 1, 3});  // a family whose one face lies on a line at these positions
  std::vector<double> line(v);
  for (size_t i = 1; i < line.size(); i += 3) line[i] = line[i + 1] = 0.0;
  expect_refused(v, box, line, flat, std::vector<int>{2, 2}, "no family face has an area");
  EXPECT_THROW(pip::match_family_faces({v, box.sizes, box.indices}, {v, box.sizes, box.indices}, dims, 0.0),
               std::invalid_argument);
}

TEST(FaceMatch, AnEmptySolidMatchesNothing) {
  const std::vector<double> none, v = box_vertices();
  Faces empty, box;
  for (const auto& q : kBoxQuads) box.add(q);
  const pip::FaceMatch m = pip::match_family_faces({none, empty.sizes, empty.indices}, {v, box.sizes, box.indices},
                                                   dims_of(6, 2));
  EXPECT_TRUE(m.face_origins.empty() && m.corner_origins.empty() && m.vertex_origins.empty());
  EXPECT_EQ(m.fallbacks, 0);
}

}  // namespace
