// pipcore.corner_looks: the add-on's corner matching (pip/looks.hpp), with the arrays checked and borrowed.
#include <cstdint>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "pip/looks.hpp"

namespace py = pybind11;

namespace {

/// The arrays one call borrows, kept alive (and converted to the kernel's types) until it returns.
class Borrowed {
 public:
  /// `obj` as a C-contiguous T array of `size` elements (`size` < 0: any), named `what` in errors.
  template <class T>
  const T* get(const py::object& obj, const std::string& what, py::ssize_t size, const std::string& kinds) {
    py::array raw = py::array::ensure(obj);
    if (!raw) {
      PyErr_Clear();
      throw py::value_error(what + " must be an array");
    }
    if (raw.size() > 0 && kinds.find(raw.dtype().kind()) == std::string::npos)
      throw py::value_error(what + " has dtype " + py::str(raw.dtype()).cast<std::string>());
    auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(raw);
    if (size >= 0 && a.size() != size)
      throw py::value_error(what + " has " + std::to_string(a.size()) + " values, expected " + std::to_string(size));
    held_.push_back(a);
    return a.data();
  }
  const int32_t* ints(const py::object& o, const std::string& w, py::ssize_t n) {
    return get<int32_t>(o, w, n, "iu");
  }
  const double* floats(const py::object& o, const std::string& w, py::ssize_t n) {
    return get<double>(o, w, n, "fiu");
  }
  const uint8_t* flags(const py::object& o, const std::string& w, py::ssize_t n) {
    return get<uint8_t>(o, w, n, "biu");
  }

 private:
  std::vector<py::object> held_;
};

int length(const py::object& obj) { return static_cast<int>(py::len(obj)); }

/// A looks.SourceLooks (any object with its array attributes) as borrowed SourceCorners.
pip::SourceCorners source_of(const py::object& s, int i, Borrowed& b) {
  const std::string name = "sources[" + std::to_string(i) + "].";
  pip::SourceCorners c;
  c.num_vertices = length(s.attr("positions"));
  c.num_loops = length(s.attr("loop_vertex"));
  c.num_polygons = length(s.attr("polygon_normals"));
  c.num_edges = length(s.attr("edge_sharp"));
  c.loop_vertex = b.ints(s.attr("loop_vertex"), name + "loop_vertex", c.num_loops);
  c.loop_polygon = b.ints(s.attr("loop_polygon"), name + "loop_polygon", c.num_loops);
  c.loop_next = b.ints(s.attr("loop_next"), name + "loop_next", c.num_loops);
  c.loop_edge = b.ints(s.attr("loop_edge"), name + "loop_edge", c.num_loops);
  c.corner_normals = b.floats(s.attr("corner_normals"), name + "corner_normals", 3 * c.num_loops);
  c.polygon_normals = b.floats(s.attr("polygon_normals"), name + "polygon_normals", 3 * c.num_polygons);
  c.smooth = b.flags(s.attr("smooth"), name + "smooth", c.num_polygons);
  c.edge_sharp = b.flags(s.attr("edge_sharp"), name + "edge_sharp", c.num_edges);
  c.edge_seam = b.flags(s.attr("edge_seam"), name + "edge_seam", c.num_edges);
  return c;
}

py::tuple corner_looks(const py::object& face_sizes, const py::object& face_indices, const py::object& face_shape,
                       const py::object& face_dims, const py::object& face_polygons, const py::object& middle,
                       const std::vector<py::object>& ends, const std::vector<py::object>& sources) {
  Borrowed b;
  pip::FamilyCorners f;
  f.k = static_cast<int>(sources.size());
  f.num_faces = length(face_sizes);
  f.num_corners = length(face_indices);
  f.num_vertices = length(middle);
  f.face_sizes = b.ints(face_sizes, "face_sizes", -1);
  f.face_indices = b.ints(face_indices, "face_indices", -1);
  f.face_shape = b.ints(face_shape, "face_shape", f.num_faces);
  f.face_dims = b.ints(face_dims, "face_dims", static_cast<py::ssize_t>(f.num_faces) * f.k);
  f.face_polygons = b.ints(face_polygons, "face_polygons", static_cast<py::ssize_t>(f.num_faces) * f.k);
  f.middle = b.floats(middle, "middle", 3 * static_cast<py::ssize_t>(f.num_vertices));
  if (ends.size() != sources.size()) throw py::value_error("ends and sources must have one entry per control");
  for (size_t i = 0; i < ends.size(); ++i) f.ends.push_back(b.ints(ends[i], "ends", f.num_vertices));
  std::vector<pip::SourceCorners> corners;
  for (size_t i = 0; i < sources.size(); ++i) corners.push_back(source_of(sources[i], static_cast<int>(i), b));
  pip::CornerLooks r;
  {
    py::gil_scoped_release release;
    r = pip::corner_looks(f, corners);
  }
  const auto adopt = [](auto&& v, py::ssize_t cols) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    auto* heap = new std::vector<T>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    const auto n = static_cast<py::ssize_t>(heap->size());
    std::vector<py::ssize_t> shape{cols > 0 ? n / cols : n};
    if (cols > 0) shape.push_back(cols);
    return py::array(py::dtype::of<T>(), shape, {}, heap->data(), owner);
  };
  py::array smooth = adopt(std::move(r.smooth), 0);
  return py::make_tuple(adopt(std::move(r.loops), 0), adopt(std::move(r.normals), 3), smooth.attr("astype")("bool"),
                        adopt(std::move(r.sharp), 2), adopt(std::move(r.seam), 2), adopt(std::move(r.face_normals), 3));
}

py::array exact_vertices(const py::object& positions, const py::object& loop_vertex, const py::object& points) {
  Borrowed b;
  const int nv = length(positions), nl = length(loop_vertex), np = length(points);
  const double* xyz = b.floats(positions, "positions", 3 * static_cast<py::ssize_t>(nv));
  const int32_t* loops = b.ints(loop_vertex, "loop_vertex", nl);
  const double* query = b.floats(points, "points", 3 * static_cast<py::ssize_t>(np));
  std::vector<int32_t> found;
  {
    py::gil_scoped_release release;
    found = pip::exact_vertices(xyz, nv, loops, nl, query, np);
  }
  auto* heap = new std::vector<int32_t>(std::move(found));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<int32_t>*>(p); });
  return py::array(py::dtype::of<int32_t>(), {static_cast<py::ssize_t>(heap->size())}, {}, heap->data(), owner);
}

}  // namespace

void bind_looks(py::module_& m) {
  m.def("exact_vertices", &exact_vertices, py::arg("positions"), py::arg("loop_vertex"), py::arg("points"),
        R"doc(
(P,) int32: for each of the points (P, 3), the vertex of positions (V, 3) at exactly that position (bit for
bit) that some loop of loop_vertex (L,) uses, else -1; every answer is -1 when two used vertices share a
position (then a k-d tree must pick the nearest). ValueError for a bad shape or index. Releases the GIL.)doc");
  m.def("corner_looks", &corner_looks, py::arg("face_sizes"), py::arg("face_indices"), py::arg("face_shape"),
        py::arg("face_dims"), py::arg("face_polygons"), py::arg("middle"), py::arg("ends"), py::arg("sources"),
        R"doc(
Which loop of which source every corner of a family takes its looks from, in one pass (the add-on's looks.py
documents the rules). face_sizes (F,), face_indices (C,), face_shape (F,) in [0, k), face_dims and
face_polygons (F, k), middle (M, 3) float positions where no face is degenerate; ends: k arrays (M,), the
vertex of source i each family vertex lies on; sources: k objects with the array attributes of
looks.SourceLooks (positions, loop_vertex, loop_polygon, loop_next, loop_edge, corner_normals,
polygon_normals, smooth, edge_sharp, edge_seam), moved into the family's frame.
Returns (loops (C,) int32, normals (C, 3), smooth (F,) bool, sharp (S, 2) int32, seam (S, 2) int32,
face_normals (F, 3)): sharp holds the edges along a source's sharp edge and those between faces of different
face_dims rows; face_normals are the faces' unit Newell normals at middle. ValueError for a wrong shape,
dtype or index. Releases the GIL.)doc");
}
