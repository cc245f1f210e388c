// A PIP is a view of its k = 2 combination, and a Gauss map a view of its polyhedron's mesh: nothing copied,
// nothing read after it is freed (the ASan build runs these too).
#include <gtest/gtest.h>

#include <map>

#include "gauss_map.hpp"
#include "pip/combine.hpp"
#include "pip/pip.hpp"
#include "shapes.hpp"

namespace pip::test {
namespace {

TEST(Views, PipReadsItsCombinationInPlace) {
  const Pip p = interpolate(box().build(), octahedron().build());
  const Combination& c = p.combination();
  const int m = p.num_vertices();
  ASSERT_EQ(c.k, 2);
  EXPECT_EQ(p.v0().data(), c.controls.data());
  EXPECT_EQ(p.v1().data(), c.controls.data() + m);
  EXPECT_EQ(&p.face_sizes(), &c.face_sizes);
  // cube ⊕ octahedron (closed form, as in test_properties): 6 F⊕V squares, 8 V⊕F triangles, 12 E⊕E faces.
  std::map<FaceKind, int> kinds;
  for (int f = 0; f < p.num_faces(); ++f) kinds[p.face_kind(f)]++;
  EXPECT_EQ(kinds, (std::map<FaceKind, int>{{FaceKind::kVF, 8}, {FaceKind::kEE, 12}, {FaceKind::kFV, 6}}));
  for (int v = 0; v < m; ++v) {  // vertex v of the PIP sits at its A vertex at t = 0 and its B vertex at t = 1
    EXPECT_EQ(p.v0()[v], box().build().vertex(p.source(v)[0]));
    EXPECT_EQ(p.v1()[v], octahedron().build().vertex(p.source(v)[1]));
  }
}

TEST(Views, GaussMapOutlivesItsPolyhedron) {
  // The map of a partial sum is built from a Polyhedron that combine() then drops: the map keeps the mesh.
  const detail::GaussMap m = [] { return detail::build_gauss_map(icosphere(2).build()); }();
  EXPECT_EQ(detail::check_gauss_map(m), "");
  EXPECT_EQ(m.num_vertices() - m.num_halfedges() / 2 + m.num_faces(), 2);  // Euler: a sphere
  for (int h = 0; h < m.num_halfedges(); ++h) {
    EXPECT_EQ(m.from(m.next(h)), m.to(h));
    EXPECT_EQ(m.prev(m.next(h)), h);
    EXPECT_EQ(m.face(m.next(h)), m.face(h));
    EXPECT_EQ(m.from(detail::GaussMap::opposite(h)), m.to(h));
  }
}

}  // namespace
}  // namespace pip::test
