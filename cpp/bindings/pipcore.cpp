// pipcore: validation and numpy conversion around the kernel, nothing else. One binding function per type or
// topic; PYBIND11_MODULE only calls them.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "pip/boundary.hpp"
#include "pip/solid.hpp"
#include "pip/combine.hpp"
#include "pip/face_match.hpp"
#include "pip/hash.hpp"
#include "pip/measures.hpp"
#include "pip/pip.hpp"
#include "pip/polyhedron.hpp"
#include "pip/progress.hpp"
#include "pip/self_intersection.hpp"

namespace py = pybind11;

void bind_looks(py::module_& m);  // bindings/looks.cpp: the add-on's corner matching (#13)

namespace bind {
/// The `self` of a method of T: a handle that pybind11 accepts only for an instance of T and names as T in the
/// signatures (a plain py::handle would read "self: handle"). constructed() below checks that it holds a T.
template <class T>
struct Self {
  py::handle handle;
};
}  // namespace bind

namespace pybind11::detail {
template <class T>
struct type_caster<bind::Self<T>> {
  PYBIND11_TYPE_CASTER(bind::Self<T>, make_caster<T>::name);
  bool load(handle src, bool) {
    if (!isinstance<T>(src)) return false;
    value.handle = src;
    return true;
  }
};
}  // namespace pybind11::detail

namespace {

using bind::Self;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A read-only numpy view of `data` (rows × cols of T) that keeps `owner` alive.
template <class T>
py::array view(const T* data, py::ssize_t rows, py::ssize_t cols, py::handle owner) {
  std::vector<py::ssize_t> shape{rows};
  if (cols > 0) shape.push_back(cols);
  py::array a(py::dtype::of<T>(), shape, {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// Hands a vector to numpy without copying: the capsule owns it.
template <class T>
py::array adopt(std::vector<T>&& v, py::ssize_t rows, py::ssize_t cols) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<py::ssize_t> shape{rows};
  if (cols > 0) shape.push_back(cols);
  return py::array(py::dtype::of<T>(), shape, {}, heap->data(), owner);
}

/// A read-only numpy view of `data` with any shape that keeps `owner` alive.
template <class T>
py::array view_shaped(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array a(py::dtype::of<T>(), shape, {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A Bézier PIP and a bilinear patch are combinations whose weights come from one or two parameters.
struct BezierPip : pip::Combination {};
struct BilinearPatch : pip::Combination {};

std::vector<const pip::Polyhedron*> shape_list(const std::vector<std::shared_ptr<pip::Polyhedron>>& shapes) {
  std::vector<const pip::Polyhedron*> out;
  for (const auto& s : shapes) {
    if (!s) throw py::value_error("every shape must be a Polyhedron");
    out.push_back(s.get());
  }
  return out;
}

py::array positions_array(const pip::Combination& c, const std::vector<double>& weights) {
  for (double w : weights)
    if (!std::isfinite(w)) throw py::value_error("weights must be finite");
  std::vector<double> xyz;
  xyz.reserve(3 * c.num_vertices());
  for (const auto& q : pip::positions(c, weights)) xyz.insert(xyz.end(), {q.x, q.y, q.z});
  return adopt(std::move(xyz), c.num_vertices(), 3);
}

std::vector<double> read_vertices(const py::object& obj) {
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw py::value_error("vertices must be an (N, 3) array of numbers");
  }
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error("vertices must have shape (N, 3), got " + std::string(py::str(py::tuple(py::cast(
                              std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()))))));
  return std::vector<double>(a.data(), a.data() + a.size());
}

/// The integers of an array argument as int32, refusing what a cast would change: a float array (0.7 would
/// become vertex 0) and values outside int32 (2^32 + 1 would become vertex 1), each named with its real value.
std::vector<int> read_ints(const py::object& obj, const char* what, int ndim) {
  py::array raw = py::array::ensure(obj);
  if (!raw || raw.ndim() != ndim) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + " must be a " + std::to_string(ndim) + "-D integer array");
  }
  const char kind = raw.dtype().kind();
  if (raw.size() > 0 && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(what) + " must be integers, got an array of " +
                          py::str(raw.dtype()).cast<std::string>());
  auto wide = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(raw);
  std::vector<int> out(static_cast<size_t>(wide.size()));
  const long long* v = wide.data();
  for (size_t i = 0; i < out.size(); ++i) {
    if (v[i] < INT32_MIN || v[i] > INT32_MAX)
      throw py::value_error(std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) +
                            " is out of range (indices and sizes must fit in 32 bits)");
    out[i] = static_cast<int>(v[i]);
  }
  return out;
}

/// Faces as a sequence of index sequences, or an (F, k) integer array of equal-sized polygons.
void read_faces(const py::object& obj, std::vector<int>& sizes, std::vector<int>& indices) {
  if (py::isinstance<py::array>(obj) && py::array(obj).ndim() == 2) {
    const py::array a(obj);
    indices = read_ints(obj, "faces", 2);
    sizes.assign(static_cast<size_t>(a.shape(0)), static_cast<int>(a.shape(1)));
    return;
  }
  if (!py::isinstance<py::iterable>(obj) || py::isinstance<py::str>(obj))
    throw py::value_error("faces must be a sequence of vertex index sequences");
  size_t f = 0;
  for (py::handle face : obj) {
    if (!py::isinstance<py::iterable>(face) || py::isinstance<py::str>(face))
      throw py::value_error("face " + std::to_string(f) + " is not a sequence of vertex indices");
    int n = 0;
    for (py::handle i : face) {
      if (!py::isinstance<py::int_>(i) && !(py::isinstance<py::array>(i) || PyIndex_Check(i.ptr())))
        throw py::value_error("face " + std::to_string(f) + " has a non-integer vertex index");
      const long long v = py::int_(py::reinterpret_borrow<py::object>(i)).cast<long long>();
      if (v < INT32_MIN || v > INT32_MAX)
        throw py::value_error("face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                              ", out of range (indices must fit in 32 bits)");
      indices.push_back(static_cast<int>(v));
      ++n;
    }
    sizes.push_back(n), ++f;
  }
}

pip::Method parse_method(const std::string& m) {
  if (m == "auto") return pip::Method::kAuto;
  if (m == "convex") return pip::Method::kConvex;
  if (m == "general") return pip::Method::kGeneral;
  throw py::value_error("method must be 'auto', 'convex' or 'general', got '" + m + "'");
}

py::array flat_int(std::vector<int>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return adopt(std::move(v), n, 0);
}

// Read-only views of the kernel's result arrays, by element type: (n, 3) float64, (n, 2) int32, (n,) int32,
// (n,) int8. `owner` (the Python object) keeps the vector alive.
py::array view_of(const std::vector<glm::dvec3>& v, py::handle owner) {
  return view(reinterpret_cast<const double*>(v.data()), static_cast<py::ssize_t>(v.size()), 3, owner);
}
py::array view_of(const std::vector<int>& v, py::handle owner) {
  return view(v.data(), static_cast<py::ssize_t>(v.size()), 0, owner);
}

/// The T behind `self`. An object made by T.__new__ without __init__ has no holder and its value is garbage:
/// TypeError then, for every method and property, instead of a crash or nonsense arrays.
template <class T>
const T& constructed(Self<T> s) {
  const py::handle self = s.handle;
  if (!reinterpret_cast<py::detail::instance*>(self.ptr())->get_value_and_holder().holder_constructed())
    throw py::type_error(std::string(py::str(py::type::handle_of(self).attr("__name__"))) +
                         " object was created without being initialised (by __new__): it holds no data; make one "
                         "with Polyhedron(...), interpolate, combine, bezier or bilinear");
  return self.cast<const T&>();
}

/// A getter `f(const T&)` (a lambda or a member function) bound as a method of an object checked first.
template <class T, class F>
auto checked(F f) {
  return [f](Self<T> self) { return std::invoke(f, constructed(self)); };
}

/// A method `f(const T&, args...)` bound the same way.
template <class T, class R, class... Args>
auto checked(R (*f)(const T&, Args...)) {
  return [f](Self<T> self, Args... args) { return f(constructed(self), args...); };
}

/// The combination behind a result: a Combination (BezierPIP, BilinearPatch) is one, a PIP is a view of one.
const pip::Combination& combination_of(const pip::Combination& c) { return c; }
const pip::Combination& combination_of(const pip::Pip& p) { return p.combination(); }

/// A property getter that shows the member `field` of the combination behind a T as a read-only array owned
/// by the Python object.
template <class T, class V>
auto member_view(V pip::Combination::*field) {
  return [field](Self<T> self) { return view_of(combination_of(constructed(self)).*field, self.handle); };
}

/// A property getter for a per-shape member of the combination behind a T, a vector with rows of k: (rows, k).
template <class T, class V>
auto per_shape_view(std::vector<V> pip::Combination::*field) {
  return [field](Self<T> self) {
    const pip::Combination& c = combination_of(constructed(self));
    const std::vector<V>& v = c.*field;
    return view_shaped(v.data(), {static_cast<py::ssize_t>(c.k ? v.size() / c.k : 0), c.k}, self.handle);
  };
}

/// A property getter for the controls of shape i of the combination behind a T: (M, 3).
template <class T>
auto controls_view(int i) {
  return [i](Self<T> self) {
    const pip::Combination& c = combination_of(constructed(self));
    const size_t offset = 3 * static_cast<size_t>(i) * c.num_vertices();
    const double* first = reinterpret_cast<const double*>(c.controls.data()) + offset;
    return view_shaped(first, {c.num_vertices(), 3}, self.handle);
  };
}

/// The shared properties of every result: faces, normals and counts.
template <class T, class Class>
void def_faces(Class& cls, const char* indices_doc, const char* normals_doc) {
  cls.def_property_readonly("face_sizes", member_view<T>(&pip::Combination::face_sizes), "(F,) int32")
      .def_property_readonly("face_indices", member_view<T>(&pip::Combination::face_indices), indices_doc)
      .def_property_readonly("face_normals", member_view<T>(&pip::Combination::face_normals), normals_doc)
      .def_property_readonly("num_vertices", checked<T>([](const T& r) { return combination_of(r).num_vertices(); }))
      .def_property_readonly("num_faces", checked<T>([](const T& r) {
        return static_cast<int>(combination_of(r).face_sizes.size());
      }));
}

void check_tolerance(double coplanar_tolerance) {
  if (!(coplanar_tolerance >= 0 && coplanar_tolerance < 0.5))
    throw py::value_error("coplanar_tolerance must be in [0, 0.5) radians");
}

/// pipcore.CancelToken: a flag that any thread may set; a build given it stops at its next progress check.
struct CancelToken {
  std::atomic<bool> flag{false};
};

/// One build's pip::Progress from the Python arguments `progress` (a callable or None) and `cancel` (a
/// CancelToken or None). run(f) releases the GIL and runs f under it; the callback takes the GIL to run. A
/// Python exception in the callback stops the build and is raised in place of Cancelled.
class Monitor {
 public:
  Monitor(py::object callback, std::shared_ptr<CancelToken> token)
      : callback_(std::move(callback)), token_(std::move(token)) {
    if (token_) progress_.cancel = &token_->flag;
    if (!callback_.is_none())
      progress_.report = [this](std::size_t units) {
        py::gil_scoped_acquire acquire;
        try {
          return callback_(units).ptr() != Py_False;
        } catch (py::error_already_set& e) {
          error_ = std::make_shared<py::error_already_set>(std::move(e));
          return false;
        }
      };
  }

  template <class F>
  auto run(F&& f) {
    if (token_ && token_->flag.load()) throw pip::Cancelled();  // a build shorter than one check stops too
    try {
      py::gil_scoped_release release;
      pip::ProgressScope scope(progress_);
      auto out = f();
      if (token_ && token_->flag.load()) throw pip::Cancelled();  // set after the last check: still cancelled
      return out;
    } catch (const pip::Cancelled&) {  // the GIL is held again here
      if (error_) throw py::error_already_set(*error_);
      throw;
    }
  }

 private:
  py::object callback_;
  std::shared_ptr<CancelToken> token_;
  pip::Progress progress_;
  std::shared_ptr<py::error_already_set> error_;
};

template <class Result, pip::Weights kWeights = pip::Weights::kAny>
std::shared_ptr<Result> combined(const std::vector<std::shared_ptr<pip::Polyhedron>>& shapes, const std::string& method,
                                 py::object progress = py::none(), std::shared_ptr<CancelToken> cancel = nullptr) {
  const auto list = shape_list(shapes);
  const pip::Method how = parse_method(method);
  return Monitor(std::move(progress), std::move(cancel)).run([&] {
    auto out = std::make_shared<Result>();
    static_cast<pip::Combination&>(*out) = pip::combine(list, how, kWeights);
    return out;
  });
}

// ---- one binding function per type or topic ----

// GeometryError.problem: the GeometryProblem's name, indexed by its value (the order of errors.hpp).
const char* geometry_problem_name(pip::GeometryProblem problem) {
  static const char* const kNames[] = {"empty", "non_finite", "index_out_of_range", "degenerate_face", "not_closed",
                                       "not_manifold", "inconsistent_orientation", "inside_out", "zero_volume",
                                       "not_convex", "unresolvable", "self_intersecting"};
  const auto k = static_cast<size_t>(problem);
  return k < std::size(kNames) ? kNames[k] : "invalid";
}

void bind_errors_and_constants(py::module_& m) {
  m.attr("__version__") = PIP_VERSION;  // from blender_manifest.toml, through CMake
  m.attr("COPLANAR_TOLERANCE") = pip::kCoplanarAngle;
  m.attr("WELD_TOLERANCE") = pip::kWeldDistance;

  static py::exception<pip::GeometryError> geometry_error(m, "GeometryError", PyExc_ValueError);
  geometry_error.doc() =
      "The input is not a valid closed, oriented 2-manifold polyhedron; the message names the problem.";
  // Defaults for instances raised from Python; the translator below sets the kernel's on each instance.
  geometry_error.attr("problem") = "invalid";
  geometry_error.attr("vertices") = py::tuple();
  geometry_error.attr("faces") = py::tuple();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pip::GeometryError& e) {
      // An instance with the kernel's numbers, so that a caller can select what the message names.
      py::object error = py::reinterpret_borrow<py::object>(geometry_error.ptr())(e.what());
      error.attr("problem") = geometry_problem_name(e.problem());
      error.attr("vertices") = py::tuple(py::cast(e.vertices()));
      error.attr("faces") = py::tuple(py::cast(e.faces()));
      PyErr_SetObject(geometry_error.ptr(), error.ptr());
    }
  });
}

void bind_face_kind(py::module_& m) {
  py::dict kinds;
  for (auto [name, kind] : {std::pair{"VF", pip::FaceKind::kVF}, {"EE", pip::FaceKind::kEE}, {"EF", pip::FaceKind::kEF},
                            {"FV", pip::FaceKind::kFV}, {"FE", pip::FaceKind::kFE}, {"FF", pip::FaceKind::kFF}})
    kinds[name] = static_cast<int>(kind);
  py::object face_kind = py::module_::import("enum").attr("IntEnum")("FaceKind", kinds);
  face_kind.attr("__module__") = "pipcore";
  face_kind.attr("__doc__") =
      "Which features of A and B a PIP face comes from; value = 3·dim(feature of A) + dim(feature of B) "
      "(0 vertex, 1 edge, 2 face).";
  m.attr("FaceKind") = face_kind;
}

std::shared_ptr<pip::Polyhedron> polyhedron_from_faces(const py::object& vertices, const py::object& faces,
                                                       double coplanar_tolerance, bool hull_within_rounding) {
  check_tolerance(coplanar_tolerance);
  std::vector<double> xyz = read_vertices(vertices);
  std::vector<int> sizes, indices;
  read_faces(faces, sizes, indices);
  py::gil_scoped_release release;
  pip::PolyhedronOptions options{coplanar_tolerance};
  options.hull_within_rounding = hull_within_rounding;
  return std::make_shared<pip::Polyhedron>(xyz, sizes, indices, options);
}

std::shared_ptr<pip::Polyhedron> polyhedron_from_loops(const py::object& vertices, const py::object& face_sizes,
                                                       const py::object& face_indices, double coplanar_tolerance,
                                                       bool hull_within_rounding) {
  check_tolerance(coplanar_tolerance);
  std::vector<double> xyz = read_vertices(vertices);
  std::vector<int> s = read_ints(face_sizes, "face_sizes", 1), i = read_ints(face_indices, "face_indices", 1);
  py::gil_scoped_release release;
  pip::PolyhedronOptions options{coplanar_tolerance};
  options.hull_within_rounding = hull_within_rounding;
  return std::make_shared<pip::Polyhedron>(xyz, s, i, options);
}

py::array polyhedron_vertices(const pip::Polyhedron& p) {
  std::vector<double> xyz;
  xyz.reserve(3 * static_cast<size_t>(p.num_vertices()));
  for (int v = 0; v < p.num_vertices(); ++v) {
    const glm::dvec3 q = p.vertex(v);
    xyz.insert(xyz.end(), {q.x, q.y, q.z});
  }
  return adopt(std::move(xyz), p.num_vertices(), 3);
}

py::array polyhedron_edges(const pip::Polyhedron& p) { return adopt(p.edges(), p.num_edges(), 2); }

std::string polyhedron_repr(const pip::Polyhedron& p) {
  return "<pipcore.Polyhedron " + std::to_string(p.num_vertices()) + " vertices, " + std::to_string(p.num_faces()) +
         " faces, " + (p.is_convex() ? "convex" : "non-convex") + ">";
}

// module_local (every class): the add-on may load this file as pip_addon.pipcore beside a pipcore on sys.path.
void bind_polyhedron(py::module_& m) {
  py::class_<pip::Polyhedron, std::shared_ptr<pip::Polyhedron>>(m, "Polyhedron", py::module_local(), R"doc(
A closed, oriented 2-manifold polyhedron, validated and conditioned.

vertices: (N, 3) array-like of finite floats. faces: a sequence of index sequences (or an (F, k) integer
array), each polygon counter-clockwise seen from outside. Conditioning welds coincident vertices
(WELD_TOLERANCE of the bounding-box diagonal), merges neighbouring faces whose normals differ by less than
coplanar_tolerance radians, and drops vertices left in the middle of a straight edge.
Raises GeometryError (a ValueError) naming the problem: not closed, not 2-manifold, inconsistently
oriented, inside-out, NaN or infinite coordinates, index out of range, degenerate face, zero volume,
self-intersecting (faces that cross, touch or overlap: pipcore.self_intersections lists them).)doc")
      .def(py::init(&polyhedron_from_faces), py::arg("vertices"), py::arg("faces"),
           py::arg("coplanar_tolerance") = pip::kCoplanarAngle, py::arg("hull_within_rounding") = true)
      .def_static("from_arrays", &polyhedron_from_loops, py::arg("vertices"), py::arg("face_sizes"),
                  py::arg("face_indices"), py::arg("coplanar_tolerance") = pip::kCoplanarAngle,
                  py::arg("hull_within_rounding") = true,
                  "Builds from Blender-style loops: face_sizes (F,) and face_indices (sum(face_sizes),) integer arrays.")
      .def_property_readonly("vertices", checked<pip::Polyhedron>(&polyhedron_vertices), "(N, 3) float64: the conditioned vertices")
      .def_property_readonly("face_sizes", checked<pip::Polyhedron>([](const pip::Polyhedron& p) { return flat_int(p.face_sizes()); }),
                             "(F,) int32: vertices per conditioned face")
      .def_property_readonly("face_indices", checked<pip::Polyhedron>([](const pip::Polyhedron& p) { return flat_int(p.face_indices()); }),
                             "(sum(face_sizes),) int32: the conditioned polygons, concatenated")
      .def_property_readonly("edges", checked<pip::Polyhedron>(&polyhedron_edges),
                             "(E, 2) int32: vertex pairs; the row is the edge id used by PIP.face_sources")
      .def_property_readonly("edge_faces", checked<pip::Polyhedron>([](const pip::Polyhedron& p) {
        return flat_int(pip::edge_faces(p)); }), "(E,) int32: the lower-numbered of the two faces of each edge")
      .def_property_readonly("vertex_map", [](Self<pip::Polyhedron> self) { return view_of(constructed(self).vertex_map(), self.handle); },
                             "(N_in,) int32: input vertex -> conditioned vertex, -1 where the vertex was dropped")
      .def_property_readonly("face_map", [](Self<pip::Polyhedron> self) { return view_of(constructed(self).face_map(), self.handle); },
                             "(F_in,) int32: input face -> conditioned face it was merged into (-1 if it collapsed)")
      .def_property_readonly("is_convex", checked<pip::Polyhedron>(&pip::Polyhedron::is_convex))
      .def_property_readonly("replaced_by_hull", checked<pip::Polyhedron>(&pip::Polyhedron::replaced_by_hull),
                             "True when the mesh was convex only up to float32 rounding and is its exact convex hull")
      .def_property_readonly("hull_dropped", checked<pip::Polyhedron>(&pip::Polyhedron::hull_dropped),
                             "input vertices not on that hull (0 unless replaced_by_hull)")
      .def_property_readonly("hull_deviation", checked<pip::Polyhedron>(&pip::Polyhedron::hull_deviation),
                             "how far, at most, the mesh's surface lay inside that hull (0 unless replaced_by_hull)")
      .def_property_readonly("volume", checked<pip::Polyhedron>(&pip::Polyhedron::volume))
      .def_property_readonly("num_vertices", checked<pip::Polyhedron>(&pip::Polyhedron::num_vertices))
      .def_property_readonly("num_faces", checked<pip::Polyhedron>(&pip::Polyhedron::num_faces))
      .def("__repr__", checked<pip::Polyhedron>(&polyhedron_repr));
}

/// A parameter of a family (t, u or v): finite and in [0, 1]. Outside it a weight is negative, which is no
/// Minkowski sum (the mesh could pass through itself), so it is refused rather than extrapolated.
void check_parameter(const char* name, double x) {
  if (!std::isfinite(x))
    throw py::value_error(std::string(name) + " must be a finite number, got " + py::str(py::float_(x)).cast<std::string>());
  if (x < 0.0 || x > 1.0)
    throw py::value_error(std::string(name) + " must be in [0, 1], got " + py::str(py::float_(x)).cast<std::string>() +
                          " (outside it a weight is negative: no Minkowski sum)");
}

py::array pip_positions(const pip::Pip& p, double t) {
  check_parameter("t", t);
  const pip::Span<glm::dvec3> v0 = p.v0(), v1 = p.v1();
  std::vector<double> xyz(3 * v0.size());
  for (size_t i = 0; i < v0.size(); ++i) {
    const glm::dvec3 q = (1 - t) * v0[i] + t * v1[i];
    xyz[3 * i] = q.x, xyz[3 * i + 1] = q.y, xyz[3 * i + 2] = q.z;
  }
  return adopt(std::move(xyz), static_cast<py::ssize_t>(v0.size()), 3);
}

std::string pip_repr(const pip::Pip& p) {
  return "<pipcore.PIP " + std::to_string(p.num_vertices()) + " vertices, " + std::to_string(p.num_faces()) +
         " faces, " + (p.exact() ? "exact" : "superset") + ">";
}

/// PIP.face_kinds: the one array of a PIP that its combination does not hold (it has face_dims, two per face),
/// made on each read: F bytes, read-only like the views.
py::array pip_face_kinds(const pip::Pip& p) {
  std::vector<std::int8_t> kinds(static_cast<size_t>(p.num_faces()));
  for (int f = 0; f < p.num_faces(); ++f) kinds[f] = static_cast<std::int8_t>(p.face_kind(f));
  py::array a = adopt(std::move(kinds), p.num_faces(), 0);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// ------------------------------------------------------------------ the exact solid at given weights (#12)

constexpr const char* kBoundaryDoc = R"doc(
pipcore.Boundary: the exact solid at these parameters (weights), a closed oriented 2-manifold: the faces that
collapse there (zero area at t = 0 or 1, or at a zero weight) dropped, the vertices that coincide there merged
by the shape vertices they come from. Convex (exact) families only: ValueError on a superset.)doc";

std::shared_ptr<pip::Boundary> boundary_of(const pip::Combination& c, const std::vector<double>& weights) {
  py::gil_scoped_release release;
  return std::make_shared<pip::Boundary>(pip::boundary(c, weights));
}

std::shared_ptr<pip::Boundary> pip_boundary(const pip::Pip& p, double t) {
  check_parameter("t", t);
  return boundary_of(p.combination(), {1 - t, t});
}
py::array combination_positions(const pip::Combination& c, const std::vector<double>& weights);

std::shared_ptr<pip::Boundary> combination_boundary(const pip::Combination& c, const std::vector<double>& weights) {
  combination_positions(c, weights);  // the same checks of the weights
  return boundary_of(c, weights);
}
std::shared_ptr<pip::Boundary> bezier_boundary(const BezierPip& c, double t) {
  check_parameter("t", t);
  return boundary_of(c, pip::bernstein_weights(c.k - 1, t));
}
std::shared_ptr<pip::Boundary> bilinear_boundary(const BilinearPatch& c, double u, double v) {
  check_parameter("u", u);
  check_parameter("v", v);
  return boundary_of(c, pip::bilinear_weights(u, v));
}

/// A Combination from arrays (a family read back from a Blender mesh), checked as the bindings check input.
pip::Combination combination_from_arrays(const py::object& controls, const py::object& sources,
                                         const py::object& face_sizes, const py::object& face_indices,
                                         const py::object& face_dims) {
  auto xyz = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(controls);
  if (!xyz || xyz.ndim() != 3 || xyz.shape(2) != 3 || xyz.shape(0) < 1)
    throw py::value_error("controls must be a (k, M, 3) float array with k >= 1");
  pip::Combination c;
  c.k = static_cast<int>(xyz.shape(0));
  const auto m = static_cast<size_t>(xyz.shape(1));
  for (size_t i = 0; i < static_cast<size_t>(c.k) * m; ++i) {
    const double* q = xyz.data() + 3 * i;
    if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]))
      throw py::value_error("controls must be finite");
    c.controls.emplace_back(q[0], q[1], q[2]);
  }
  c.sources = read_ints(sources, "sources", 2);
  c.face_sizes = read_ints(face_sizes, "face_sizes", 1);
  c.face_indices = read_ints(face_indices, "face_indices", 1);
  const std::vector<int> dims = read_ints(face_dims, "face_dims", 2);
  if (c.sources.size() != m * c.k) throw py::value_error("sources must be (M, k)");
  if (dims.size() != c.face_sizes.size() * c.k) throw py::value_error("face_dims must be (F, k)");
  long long total = 0;
  for (int n : c.face_sizes) {
    if (n < 3) throw py::value_error("every face needs at least 3 corners");
    total += n;
  }
  if (total != static_cast<long long>(c.face_indices.size()))
    throw py::value_error("face_indices must have sum(face_sizes) entries");
  for (int v : c.face_indices)
    if (v < 0 || static_cast<size_t>(v) >= m) throw py::value_error("face_indices out of range: " + std::to_string(v));
  for (int d : dims)
    if (d < 0 || d > 2) throw py::value_error("face_dims must be 0, 1 or 2");
  c.face_dims.assign(dims.begin(), dims.end());
  c.face_normals.assign(c.face_sizes.size(), glm::dvec3(0.0));
  return c;
}

/// A property getter for an array member of a Boundary (its own: member_view is about to change with #15).
template <class V>
auto boundary_view(V pip::Boundary::*field) {
  return [field](Self<pip::Boundary> self) { return view_of(constructed(self).*field, self.handle); };
}

#define PIP_PROGRESS_ARGS py::arg("progress") = py::none(), py::arg("cancel") = nullptr

void bind_boundary(py::module_& m) {
  py::class_<pip::Boundary, std::shared_ptr<pip::Boundary>>(m, "Boundary", py::module_local(),
      "The exact solid of a family at given parameters: a closed, oriented 2-manifold mesh.")
      .def_property_readonly("vertices", boundary_view(&pip::Boundary::vertices), "(V, 3) float64")
      .def_property_readonly("face_sizes", boundary_view(&pip::Boundary::face_sizes), "(F,) int32")
      .def_property_readonly("face_indices", boundary_view(&pip::Boundary::face_indices),
                             "(sum(face_sizes),) int32: polygons counter-clockwise seen from outside")
      .def_property_readonly("face_normals", boundary_view(&pip::Boundary::face_normals),
                             "(F, 3) float64: unit outward normals, the family faces' (zeros from arrays)")
      .def_property_readonly("face_origins", boundary_view(&pip::Boundary::face_origins),
                             "(F,) int32: the family face each face is")
      .def_property_readonly("corner_origins", boundary_view(&pip::Boundary::corner_origins),
                             "(sum(face_sizes),) int32: the family corner (index into its face_indices) behind each")
      .def_property_readonly("vertex_origins", boundary_view(&pip::Boundary::vertex_origins),
                             "(V,) int32: a family vertex at each vertex")
      .def_property_readonly("num_vertices", checked<pip::Boundary>([](const pip::Boundary& b) {
        return static_cast<int>(b.vertices.size());
      }))
      .def_property_readonly("num_faces", checked<pip::Boundary>([](const pip::Boundary& b) {
        return static_cast<int>(b.face_sizes.size());
      }))
      .def("__repr__", checked<pip::Boundary>([](const pip::Boundary& b) {
        return "<pipcore.Boundary " + std::to_string(b.vertices.size()) + " vertices, " +
               std::to_string(b.face_sizes.size()) + " faces>";
      }));
  m.def("general_boundary", [](const pip::Polyhedron& a, const pip::Polyhedron& b, const pip::Pip& p, double t,
                                py::object progress, std::shared_ptr<CancelToken> cancel) {
    return Monitor(std::move(progress), std::move(cancel)).run([&] {
      return std::make_shared<pip::Boundary>(pip::general_boundary(a, b, p, t));
    });
  }, py::arg("a"), py::arg("b"), py::arg("pip"), py::arg("t"), PIP_PROGRESS_ARGS, R"doc(
The exact solid of C(t) = (1-t)·a ⊕ t·b for any closed shapes, 0 < t < 1, from their PIP (interpolate(a, b)):
the PIP's faces at t cut where they meet, the pieces with the outside in front kept (exact predicates
throughout; vertices rounded to double at the end). A Boundary: closed, oriented 2-manifold; faces are the
kept parts of PIP faces (face_origins), each PIP face's parts merged into one polygon where they form one without
a hole (faces may be non-convex); vertex_origins is -1 at cut points.
GeometryError (kUnresolvable) if a piece cannot be classified or the pieces do not close. Works in threads (the
machine's cores up to 8; PIPCORE_THREADS=N sets how many, 1 for the caller's alone; the solid is the same with
any number). progress(units) is called on the calling thread every 4,096 units (pieces cut or classified; False
cancels); cancel: a CancelToken.)doc");
  m.def("general_family_boundary", [](const pip::Polyhedron& a, const pip::Polyhedron& b, const py::object& controls,
                                      const py::object& sources, const py::object& face_sizes,
                                      const py::object& face_indices, const py::object& face_dims, double t,
                                      py::object progress, std::shared_ptr<CancelToken> cancel) {
    const pip::Combination c = combination_from_arrays(controls, sources, face_sizes, face_indices, face_dims);
    if (c.k != 2) throw py::value_error("controls must be (2, M, 3): a PIP's family");
    return Monitor(std::move(progress), std::move(cancel)).run([&] {
      return std::make_shared<pip::Boundary>(pip::general_boundary(a, b, c, t));
    });
  }, py::arg("a"), py::arg("b"), py::arg("controls"), py::arg("sources"), py::arg("face_sizes"),
     py::arg("face_indices"), py::arg("face_dims"), py::arg("t"), PIP_PROGRESS_ARGS, R"doc(
general_boundary of a PIP given as arrays (as a Blender mesh holds it, see combination_boundary): controls
(2, M, 3), sources (M, 2), face_sizes, face_indices, face_dims (F, 2); a and b the two shapes whose general PIP
the faces are (their sum's boundary must lie in the faces). face_normals of the result are zero.)doc");
  m.def("combination_boundary", [](const py::object& controls, const py::object& sources, const py::object& face_sizes,
                                   const py::object& face_indices, const py::object& face_dims,
                                   const std::vector<double>& weights) {
    const pip::Combination c = combination_from_arrays(controls, sources, face_sizes, face_indices, face_dims);
    return combination_boundary(c, weights);
  }, py::arg("controls"), py::arg("sources"), py::arg("face_sizes"), py::arg("face_indices"), py::arg("face_dims"),
     py::arg("weights"), R"doc(
Combination.boundary(weights) of a convex family given as arrays (as a Blender mesh holds it): controls
(k, M, 3), sources (M, k) the shape vertex of each vertex (equal ids merge), face_sizes, face_indices,
face_dims (F, k). The caller vouches that the faces are an exact convex family.)doc");
}

// A PIP is a view of its k = 2 combination: every array but face_kinds is a view into the combination's.
void bind_pip(py::module_& m) {
  py::class_<pip::Pip, std::shared_ptr<pip::Pip>> cls(m, "PIP", py::module_local(),
      "A PIP: polygons over vertex pairs; vertex i moves from v0[i] (t=0) to v1[i] (t=1), face normals are constant.");
  cls.def_property_readonly("v0", controls_view<pip::Pip>(0),
                            "(M, 3) float64: positions at t = 0 (the A vertex of each pair)")
      .def_property_readonly("v1", controls_view<pip::Pip>(1),
                             "(M, 3) float64: positions at t = 1 (the B vertex of each pair)")
      .def_property_readonly("sources", per_shape_view<pip::Pip>(&pip::Combination::sources),
                             "(M, 2) int32: (A vertex, B vertex) of each PIP vertex, indices into Polyhedron.vertices")
      .def_property_readonly("face_kinds", checked<pip::Pip>(&pip_face_kinds), "(F,) int8: FaceKind values")
      .def_property_readonly("face_sources", per_shape_view<pip::Pip>(&pip::Combination::face_features),
                             "(F, 2) int32: (A feature, B feature); vertex, edge or face id according to face_kinds")
      .def_property_readonly("exact", checked<pip::Pip>(&pip::Pip::exact),
                             "True when the faces are exactly the boundary of C(t) for 0 < t < 1")
      .def_property_readonly("method", checked<pip::Pip>([](const pip::Pip& p) {
        return std::string(p.method() == pip::Method::kGeneral ? "general" : "convex");
      }))
      .def("positions", checked(&pip_positions), py::arg("t"), "(M, 3) float64: (1-t)·v0 + t·v1; ValueError unless 0 <= t <= 1")
      .def("boundary", checked(&pip_boundary), py::arg("t"), kBoundaryDoc)
      .def("__repr__", checked<pip::Pip>(&pip_repr));
  def_faces<pip::Pip>(cls, "(sum(face_sizes),) int32: polygons counter-clockwise seen from outside, indices into v0/v1",
                      "(F, 3) float64: unit outward normals, constant in t");
}

py::array combination_positions(const pip::Combination& c, const std::vector<double>& weights) {
  if (static_cast<int>(weights.size()) != c.k)
    throw py::value_error("positions needs " + std::to_string(c.k) + " weights, got " + std::to_string(weights.size()));
  for (size_t i = 0; i < weights.size(); ++i)  // Σ wᵢ·Pᵢ is a Minkowski combination for weights >= 0 only
    if (!std::isfinite(weights[i]) || weights[i] < 0.0)
      throw py::value_error("weight " + std::to_string(i) + " must be a finite number >= 0, got " +
                            py::str(py::float_(weights[i])).cast<std::string>());
  return positions_array(c, weights);
}

std::string combination_repr(const pip::Combination& c) {
  return "<pipcore.Combination of " + std::to_string(c.k) + " shapes: " + std::to_string(c.num_vertices()) +
         " vertices, " + std::to_string(c.face_sizes.size()) + " faces, " + (c.exact ? "exact" : "superset") + ">";
}

void bind_combination(py::module_& m) {
  py::class_<pip::Combination, std::shared_ptr<pip::Combination>> cls(m, "Combination", py::module_local(), R"doc(
The structure of Σ wᵢ·Pᵢ of k polyhedra, the same for all positive weights. Vertex v sits at
Σ wᵢ·controls[i, v]; controls[i, v] is vertex sources[v, i] of shape i. exact: the faces are the boundary
(convex shapes); else they are the locally supporting tentative faces, a superset whose extra faces lie inside.)doc");
  cls.def_property_readonly("k", checked<pip::Combination>(&pip::Combination::k), "number of shapes")
      .def_property_readonly("exact", checked<pip::Combination>(&pip::Combination::exact),
                             "True when the faces are exactly the boundary of Σ wᵢ·Pᵢ for all positive weights")
      .def_property_readonly("controls", [](Self<pip::Combination> self) {
        const auto& c = constructed(self);
        return view_shaped(reinterpret_cast<const double*>(c.controls.data()), {c.k, c.num_vertices(), 3}, self.handle);
      }, "(k, M, 3) float64: the position of each vertex in each shape")
      .def_property_readonly("sources", per_shape_view<pip::Combination>(&pip::Combination::sources),
                             "(M, k) int32: the vertex of each shape behind each vertex, indices into "
                             "Polyhedron.vertices")
      .def_property_readonly("face_dims", per_shape_view<pip::Combination>(&pip::Combination::face_dims),
                             "(F, k) int8: dimension of each shape's feature behind each face "
                             "(0 vertex, 1 edge, 2 face)")
      .def_property_readonly("face_features", per_shape_view<pip::Combination>(&pip::Combination::face_features),
                             "(F, k) int32: that feature's vertex, edge or face id in its shape")
      .def("positions", checked(&combination_positions), py::arg("weights"), "(M, 3) float64: Σ weights[i]·controls[i]; ValueError unless every weight is finite and >= 0")
      .def("boundary", checked(&combination_boundary), py::arg("weights"), kBoundaryDoc)
      .def("__repr__", checked<pip::Combination>(&combination_repr));
  def_faces<pip::Combination>(cls, "(sum(face_sizes),) int32: polygons counter-clockwise seen from outside",
                              "(F, 3) float64: unit outward normals, the same for all weights");
}

py::array bezier_positions(const BezierPip& c, double t) {
  check_parameter("t", t);
  return positions_array(c, pip::bernstein_weights(c.k - 1, t));
}
py::array bilinear_positions(const BilinearPatch& c, double u, double v) {
  check_parameter("u", u);
  check_parameter("v", v);
  return positions_array(c, pip::bilinear_weights(u, v));
}

void bind_bezier_and_bilinear(py::module_& m) {
  py::class_<BezierPip, pip::Combination, std::shared_ptr<BezierPip>>(m, "BezierPIP", py::module_local(),
      "A Bézier PIP of degree n = k - 1: C(t) = Σ C(n,i)·tⁱ(1-t)ⁿ⁻ⁱ·Pᵢ.")
      .def_property_readonly("degree", checked<BezierPip>([](const BezierPip& c) { return c.k - 1; }))
      .def("positions", checked(&bezier_positions),
           py::arg("t"), "(M, 3) float64: the vertices at t, Bernstein weights")
      .def("boundary", checked(&bezier_boundary), py::arg("t"), kBoundaryDoc);

  py::class_<BilinearPatch, pip::Combination, std::shared_ptr<BilinearPatch>>(m, "BilinearPatch", py::module_local(),
      "The patch S(u, v) of four shapes: S(0,0)=a, S(0,1)=b, S(1,0)=c, S(1,1)=d.")
      .def("positions", checked(&bilinear_positions),
           py::arg("u"), py::arg("v"), "(M, 3) float64: the vertices at (u, v), weights (1-u)(1-v), (1-u)v, u(1-v), uv")
      .def("boundary", checked(&bilinear_boundary), py::arg("u"), py::arg("v"), kBoundaryDoc);
}

std::shared_ptr<pip::Pip> interpolate(std::shared_ptr<pip::Polyhedron> a, std::shared_ptr<pip::Polyhedron> b,
                                      const std::string& method, py::object progress,
                                      std::shared_ptr<CancelToken> cancel) {
  if (!a || !b) throw py::value_error("interpolate needs two Polyhedron objects");
  const pip::Method how = parse_method(method);
  return Monitor(std::move(progress), std::move(cancel)).run([&] {
    return std::make_shared<pip::Pip>(pip::interpolate(*a, *b, how));
  });
}

std::shared_ptr<BezierPip> bezier(const std::vector<std::shared_ptr<pip::Polyhedron>>& shapes,
                                  const std::string& method, py::object progress, std::shared_ptr<CancelToken> cancel) {
  if (shapes.size() < 2) throw py::value_error("a Bézier PIP needs at least two shapes");
  return combined<BezierPip>(shapes, method, std::move(progress), std::move(cancel));
}

std::shared_ptr<BilinearPatch> bilinear(std::shared_ptr<pip::Polyhedron> a, std::shared_ptr<pip::Polyhedron> b,
                                        std::shared_ptr<pip::Polyhedron> c, std::shared_ptr<pip::Polyhedron> d,
                                        const std::string& method, py::object progress,
                                        std::shared_ptr<CancelToken> cancel) {
  return combined<BilinearPatch>({a, b, c, d}, method, std::move(progress), std::move(cancel));
}

/// The keyword arguments every build takes after `method`.

void bind_progress(py::module_& m) {
  static py::exception<pip::Cancelled> cancelled(m, "Cancelled", PyExc_Exception);
  cancelled.doc() = "A build was cancelled (its CancelToken was set, or its progress callback returned False).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pip::Cancelled& e) {
#if PYBIND11_VERSION_HEX >= 0x020C0000
      py::set_error(cancelled, e.what());
#else
      cancelled(e.what());
#endif
    }
  });
  py::class_<CancelToken, std::shared_ptr<CancelToken>>(m, "CancelToken", py::module_local(), R"doc(
A flag that cancels the builds it is given (interpolate, combine, bezier, bilinear: cancel=token). Any thread
may call cancel() while a build runs (the build releases the GIL); the build checks it every few thousand
faces and raises Cancelled, returning nothing.)doc")
      .def(py::init<>())
      .def("cancel", [](CancelToken& t) { t.flag.store(true); }, "Ask every build given this token to stop.")
      .def("reset", [](CancelToken& t) { t.flag.store(false); }, "Clear the flag, so the token can be used again.")
      .def_property_readonly("cancelled", [](const CancelToken& t) { return t.flag.load(); });
}

void bind_functions(py::module_& m) {
  m.def("interpolate", &interpolate, py::arg("a"), py::arg("b"), py::arg("method") = "auto", PIP_PROGRESS_ARGS, R"doc(
PIP(A, B) of two Polyhedron objects. method: "auto" (convex when both are convex), "convex", or "general".

"convex" is exact (pip.exact True) and raises GeometryError if an input is not convex; "general" (and "auto"
on non-convex input) gives the locally supporting tentative faces: they lie in C(t) and cover its boundary
for every t (pip.exact False). Releases the GIL while building.

progress: None or a callable progress(faces) called (with the GIL) every 4,096 faces made (at least the
output's count, so far); returning False cancels. cancel: None or a CancelToken. A cancelled build raises
Cancelled (an exception raised by progress is raised instead) and returns nothing. combine, bezier and
bilinear take the same two arguments.)doc");
  m.def("combine", &combined<pip::Combination>, py::arg("shapes"), py::arg("method") = "auto", PIP_PROGRESS_ARGS, R"doc(
The structure of Σ wᵢ·Pᵢ of Polyhedron objects. method: "auto" (convex when every shape is convex),
"convex" (exact; GeometryError if a shape is not convex) or "general" (the locally supporting tentative
faces of the direct sum, for any closed shapes: they lie in Σ wᵢ·Pᵢ and cover its boundary).)doc");
  m.def("sequence", &combined<pip::Combination, pip::Weights::kNeighbours>, py::arg("shapes"), py::arg("method") = "auto",
        PIP_PROGRESS_ARGS, R"doc(
The structure of Σ wᵢ·Pᵢ for neighbour weights only: at most two shapes i and i + 1 non-zero at a time, as a
PIP sequence's hat weights are (P₀ → P₁ → … → Pₙ). method as for combine. For convex shapes the same exact
result as combine; for the general method the faces of each neighbouring pair's superset, each completed with
one supporting feature of every other shape, so that its size is the sum of the pairs' and not their product:
they lie in Σ wᵢ·Pᵢ and cover its boundary for such weights (not for others: use combine).)doc");
  m.def("bezier", &bezier, py::arg("shapes"), py::arg("method") = "auto", PIP_PROGRESS_ARGS,
        "The Bézier PIP through control shapes P₀..Pₙ: degree n = len(shapes) - 1. method as for combine.");
  m.def("bilinear", &bilinear, py::arg("a"), py::arg("b"), py::arg("c"), py::arg("d"), py::arg("method") = "auto",
        PIP_PROGRESS_ARGS,
        "The bilinear patch S(u, v) with S(0,0)=a, S(0,1)=b, S(1,0)=c, S(1,1)=d. method as for combine.");
}

// ---- measures of raw loop meshes (pip/measures.hpp), for the add-on's solids and estimate ----

/// f(LoopMesh) on the three arrays, checked, with the GIL released around the pass.
template <class F>
auto on_loops(const py::object& vertices, const py::object& face_sizes, const py::object& face_indices, F f) {
  const std::vector<double> v = read_vertices(vertices);
  const std::vector<int> sizes = read_ints(face_sizes, "face_sizes", 1);
  const std::vector<int> indices = read_ints(face_indices, "face_indices", 1);
  const pip::LoopMesh mesh{v, sizes, indices};
  pip::check_loops(mesh);
  py::gil_scoped_release release;
  return f(mesh);
}

// The add-on's split of bent polygons (pip::split_bent_polygons), the arrays checked, the GIL released.
py::tuple split_bent(const py::object& vertices, const py::object& face_sizes, const py::object& face_indices,
                     const py::object& triangles, const py::object& triangle_polygons, double angle) {
  const py::array given = py::array::ensure(triangles);
  if (!given || given.ndim() != 2 || given.shape(1) != 3) {
    PyErr_Clear();
    throw py::value_error("triangles must be a (T, 3) integer array");
  }
  const std::vector<int> t = read_ints(triangles, "triangles", 2);
  const std::vector<int> owners = read_ints(triangle_polygons, "triangle_polygons", 1);
  if (!std::isfinite(angle) || angle < 0.0) throw py::value_error("angle must be a finite angle >= 0");
  pip::BentSplit r = on_loops(vertices, face_sizes, face_indices, [&](const pip::LoopMesh& mesh) {
    return pip::split_bent_polygons(mesh, t, owners, angle);
  });
  const auto nf = static_cast<py::ssize_t>(r.face_sizes.size()), nl = static_cast<py::ssize_t>(r.face_indices.size());
  const auto nt = static_cast<py::ssize_t>(r.triangle_polygons.size());
  return py::make_tuple(r.bent, adopt(std::move(r.face_sizes), nf, 0), adopt(std::move(r.face_indices), nl, 0),
                        adopt(std::move(r.owners), nf, 0), adopt(std::move(r.triangle_polygons), nt, 0));
}

// Polygons with straight corners cut into convex pieces (pip::convex_pieces), the arrays checked, the GIL released.
py::tuple convex_pieces(const py::object& vertices, const py::object& face_sizes, const py::object& face_indices,
                        double angle) {
  if (!std::isfinite(angle) || angle < 0.0) throw py::value_error("angle must be a finite angle >= 0");
  pip::ConvexPieces r = on_loops(vertices, face_sizes, face_indices, [&](const pip::LoopMesh& mesh) {
    return pip::convex_pieces(mesh, angle);
  });
  const auto nf = static_cast<py::ssize_t>(r.face_sizes.size()), nl = static_cast<py::ssize_t>(r.corners.size());
  return py::make_tuple(r.split, adopt(std::move(r.face_sizes), nf, 0), adopt(std::move(r.corners), nl, 0),
                        adopt(std::move(r.owners), nf, 0));
}

void bind_measures(py::module_& m) {
  m.def("mesh_moments", [](const py::object& v, const py::object& sizes, const py::object& indices) {
    const pip::Moments r = on_loops(v, sizes, indices, pip::mesh_moments);
    return py::make_tuple(r.volume, adopt(std::vector<double>(r.centroid.begin(), r.centroid.end()), 3, 0),
                          adopt(std::vector<double>(r.covariance.begin(), r.covariance.end()), 3, 3));
  }, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"), R"doc(
(volume, centroid (3,), covariance (3, 3)) of the solid a closed, outward polygon mesh bounds, in one pass.
vertices (N, 3) float; face_sizes (F,) and face_indices (sum of sizes,) integers. The mesh need not be a valid
Polyhedron (it is not conditioned); an open or flat one gives what its fan tetrahedra add up to. Volume 0:
the vertex mean and a zero covariance. ValueError for bad shapes, sizes or indices.)doc");
  m.def("mesh_parts", [](const py::object& v, const py::object& sizes, const py::object& indices) {
    pip::Parts r = on_loops(v, sizes, indices, pip::mesh_parts);
    const auto nf = static_cast<py::ssize_t>(r.face_part.size()), nv = static_cast<py::ssize_t>(r.vertex_part.size());
    return py::make_tuple(r.count, adopt(std::move(r.face_part), nf, 0),
                          adopt(std::move(r.vertex_part), nv, 0));
  }, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"), R"doc(
(count, face_part (F,) int32, vertex_part (N,) int32): the loose parts (polygons joined through shared
vertices), numbered in order of their lowest vertex; vertex_part is -1 for a vertex no polygon uses.)doc");
  m.def("opposite_faces", [](const py::object& v, const py::object& sizes, const py::object& indices) {
    std::vector<uint8_t> dropped = on_loops(v, sizes, indices, pip::opposite_faces);
    const auto n = static_cast<py::ssize_t>(dropped.size());
    return adopt(std::move(dropped), n, 0).attr("astype")("bool");
  }, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"), R"doc(
(F,) bool: the polygons that cancel in pairs, two polygons with the same vertex indices in opposite cyclic
order; in increasing order, each is paired with the lowest-numbered opposite polygon not paired yet (#13).)doc");
  m.def("split_bent", &split_bent, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"),
        py::arg("triangles"), py::arg("triangle_polygons"), py::arg("angle"), R"doc(
(bent, face_sizes (F',) int32, face_indices int32, owners (F',) int32, triangle_polygons (T,) int32): the mesh
with every polygon of more than 3 corners that is bent beyond ``angle`` radians (a corner off its Newell plane
by more than sin(angle) times its size) replaced by its triangles of ``triangles`` (T, 3), the tessellation
Blender draws it with, whose polygon each is in ``triangle_polygons`` (T,). ``owners``: the input polygon of
every output polygon, in input order; ``triangle_polygons``: the output polygon of each triangle of a polygon
kept whole, -1 for those of a split one. bent = 0: nothing split (the other arrays are empty). One pass in C++
(#13); ValueError for bad shapes or indices.)doc");
  m.def("convex_pieces", &convex_pieces, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"),
        py::arg("angle") = 1e-5, R"doc(
(split, face_sizes (F',) int32, corners (L',) int32, owners (F',) int32): the mesh with every polygon that has a
straight corner (its two sides on one line within ``angle`` radians, or its vertex within twice float32's
rounding of its coordinates of the line through its neighbours) cut along diagonals into convex pieces without
one; ``corners`` are indices into ``face_indices`` (the pieces' face_indices are face_indices[corners]) and
``owners`` the input polygon of each output polygon, in input order. An exact solid's polygon has corners on its
straight sides where a neighbour's vertex is; Blender's tessellation of it makes zero-area triangles there, which
its viewport draws as black pixels (#12). Polygons without a straight corner, that pass a vertex twice, have no
area or cannot be cut so are kept whole. split = 0: nothing cut (the other arrays are empty). ValueError for bad
shapes or indices.)doc");
  m.def("hash128", [](const py::buffer& data, uint64_t seed) {
    const py::buffer_info info = data.request();
    py::ssize_t expected = info.itemsize;
    for (py::ssize_t i = info.ndim - 1; i >= 0; --i) {
      if (info.shape[i] > 1 && info.strides[i] != expected)
        throw py::value_error("hash128 takes a C-contiguous buffer (numpy.ascontiguousarray)");
      expected *= info.shape[i];
    }
    const size_t size = static_cast<size_t>(info.size * info.itemsize);
    std::array<uint8_t, 16> digest;
    {
      py::gil_scoped_release release;
      digest = pip::hash128(info.ptr, size, seed);
    }
    return py::bytes(reinterpret_cast<const char*>(digest.data()), digest.size());
  }, py::arg("data"), py::arg("seed") = 0, R"doc(
16 bytes: MurmurHash3_x64_128 of the raw bytes of ``data`` (a C-contiguous buffer: a numpy array, bytes), with
``seed``. About 5× faster than hashlib.blake2b, for the add-on's keys of unchanged arrays (core/kept.py, #13);
not cryptographic. ValueError for a buffer that is not C-contiguous.)doc");
  m.def("mesh_edges", [](const py::object& sizes, const py::object& indices, int vertex_count) -> py::object {
    const std::vector<int> s = read_ints(sizes, "face_sizes", 1), i = read_ints(indices, "face_indices", 1);
    if (vertex_count < 0) throw py::value_error("vertex_count must be >= 0");
    std::optional<pip::MeshEdges> r;
    {
      py::gil_scoped_release release;
      r = pip::mesh_edges(s, i, vertex_count);
    }
    if (!r) return py::none();
    const auto ne = static_cast<py::ssize_t>(r->vertices.size() / 2), nl = static_cast<py::ssize_t>(i.size());
    return py::make_tuple(adopt(std::move(r->vertices), ne, 2), adopt(std::move(r->loop_edges), nl, 0));
  }, py::arg("face_sizes"), py::arg("face_indices"), py::arg("vertex_count"), R"doc(
(edges (E, 2) int32, loop_edges (L,) int32), or None: the edges of the polygons (face_sizes (F,), face_indices
(L,) over vertex_count vertices), each as (lower, higher) vertex, in increasing order of (lower, higher), and the
edge from each corner to its polygon's next one: the edges Blender's calc_edges makes, which the add-on writes
into a new mesh (#13). None when a corner has its next one's vertex (a zero-length edge). ValueError for sizes
that do not add up to L or indices out of range.)doc");
  m.def("gauss_arc_length", [](const py::object& v, const py::object& sizes, const py::object& indices) {
    return on_loops(v, sizes, indices, pip::gauss_arc_length);
  }, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"), R"doc(
Σ over edges shared by two polygons of the angle (radians) between their Newell normals: the total length of
the Gauss-map arcs, which the add-on's size estimate uses. Edges without an opposite loop are skipped.)doc");
}

// Exact self-intersection of raw loops (no Polyhedron needed, so it also names the faces of a mesh it refuses).
py::array self_intersections(const py::object& vertices, const py::object& face_sizes, const py::object& face_indices,
                             py::ssize_t limit) {
  const std::vector<double> xyz = read_vertices(vertices);
  const std::vector<int> s = read_ints(face_sizes, "face_sizes", 1), i = read_ints(face_indices, "face_indices", 1);
  if (limit < 0) throw py::value_error("limit must be >= 0");
  std::vector<std::array<int, 2>> pairs;
  {
    py::gil_scoped_release release;
    pairs = pip::self_intersections(xyz, s, i, static_cast<size_t>(limit));
  }
  std::vector<int> flat;
  for (const auto& p : pairs) flat.insert(flat.end(), {p[0], p[1]});
  return adopt(std::move(flat), static_cast<py::ssize_t>(pairs.size()), 2);
}

void bind_self_intersections(py::module_& m) {
  m.def("self_intersections", &self_intersections, py::arg("vertices"), py::arg("face_sizes"), py::arg("face_indices"),
        py::arg("limit") = 100, R"doc(
(P, 2) int32: the pairs of faces (i < j, sorted) that meet other than along a vertex or an edge they share:
faces that cross, a face touching another's interior, coplanar faces that overlap (coincident parts). Exact,
no tolerance, on the faces Polyhedron tests: vertices welded within WELD_TOLERANCE and bent faces split as
it does, so these are the faces that make it raise "the polyhedron intersects itself"; the mesh need not be
closed or manifold. At most `limit` pairs, the smallest first. GeometryError for a NaN coordinate or an index
out of range.)doc");
}

// ---- the k-shape exact solid's face matching (pip/face_match.hpp) ----

py::tuple match_family_faces(const py::object& vertices, const py::object& face_sizes, const py::object& face_indices,
                             const py::object& family_vertices, const py::object& family_face_sizes,
                             const py::object& family_face_indices, const py::object& face_dims,
                             double match_tolerance, double on_edge_tolerance) {
  const std::vector<double> v = read_vertices(vertices), family_v = read_vertices(family_vertices);
  const std::vector<int> sizes = read_ints(face_sizes, "face_sizes", 1);
  const std::vector<int> indices = read_ints(face_indices, "face_indices", 1);
  const std::vector<int> family_sizes = read_ints(family_face_sizes, "family_face_sizes", 1);
  const std::vector<int> family_indices = read_ints(family_face_indices, "family_face_indices", 1);
  const std::vector<int> dims = read_ints(face_dims, "face_dims", 2);
  pip::FaceMatch r;
  {
    py::gil_scoped_release release;
    r = pip::match_family_faces(pip::LoopMesh{v, sizes, indices}, pip::LoopMesh{family_v, family_sizes, family_indices},
                                dims, match_tolerance, on_edge_tolerance);
  }
  return py::make_tuple(flat_int(std::move(r.face_origins)), flat_int(std::move(r.corner_origins)),
                        flat_int(std::move(r.vertex_origins)), r.fallbacks);
}

void bind_face_match(py::module_& m) {
  m.def("match_family_faces", &match_family_faces, py::arg("vertices"), py::arg("face_sizes"),
        py::arg("face_indices"), py::arg("family_vertices"), py::arg("family_face_sizes"),
        py::arg("family_face_indices"), py::arg("face_dims"), py::arg("match_tolerance") = pip::kMatchTolerance,
        py::arg("on_edge_tolerance") = pip::kOnEdgeTolerance, R"doc(
(face_origins (F,) int32, corner_origins (L,) int32, vertex_origins (V,) int32, fallbacks): the family face,
family corner and family vertex (or -1) of each face, corner and vertex of a solid (vertices (V, 3),
face_sizes (F,), face_indices (L,)) made from a family at some weights: family_vertices (M, 3) its vertices
there (Σ wᵢ·controlsᵢ), family_face_sizes (G,), family_face_indices, face_dims (G, k). A face takes the family
face its interior point lies in, of a normal within match_tolerance and a plane within match_tolerance of the solid's size (the deepest
inside, then the nearest plane, then the fewest face_dims); fallbacks counts the faces that found none and
took the nearest parallel one (pip/face_match.hpp has the whole rule). A corner takes its family face's nearest
corner, a vertex the family vertex within on_edge_tolerance of the size. ValueError for a bad shape, dtype,
size or index. Releases the GIL and works in threads (PIPCORE_THREADS as for general_boundary).)doc");
}

// pipcore._testing: the general method's two candidate searches, each forced, which the tests and benchmarks
// compare (the test oracles of interpolate and combine); not part of the API.
void bind_testing(py::module_& parent) {
  py::module_ m = parent.def_submodule("_testing", "Test oracles of pipcore's general method; not part of the API.");
  // Registered so that `import pipcore._testing` works as for a package's submodule.
  py::module_::import("sys").attr("modules")[m.attr("__name__")] = m;
  m.def("interpolate_indexed", [](std::shared_ptr<pip::Polyhedron> a, std::shared_ptr<pip::Polyhedron> b) {
    if (!a || !b) throw py::value_error("interpolate_indexed needs two Polyhedron objects");
    py::gil_scoped_release release;
    return std::make_shared<pip::Pip>(pip::interpolate_general_indexed(*a, *b));
  }, py::arg("a"), py::arg("b"),
     "The general method through its index on the sphere of directions, whatever the size (interpolate picks\n"
     "this or interpolate_brute_force by the number of candidate pairs; both give the same faces).");
  m.def("interpolate_brute_force", [](std::shared_ptr<pip::Polyhedron> a, std::shared_ptr<pip::Polyhedron> b) {
    if (!a || !b) throw py::value_error("interpolate_brute_force needs two Polyhedron objects");
    py::gil_scoped_release release;
    return std::make_shared<pip::Pip>(pip::interpolate_general_brute_force(*a, *b));
  }, py::arg("a"), py::arg("b"),
     "The general method's faces found by testing every candidate pair: the test oracle of interpolate(method=\"general\"),\n"
     "which finds the same faces, in the same order, through an index on the sphere of directions.");
  m.def("combine_indexed", [](const std::vector<std::shared_ptr<pip::Polyhedron>>& shapes) {
    const auto list = shape_list(shapes);
    py::gil_scoped_release release;
    return std::make_shared<pip::Combination>(pip::combine_general(list, pip::Search::kIndex));
  }, py::arg("shapes"), "The general method through its index on the sphere of directions, whatever the size.");
  m.def("combine_brute_force", [](const std::vector<std::shared_ptr<pip::Polyhedron>>& shapes) {
    const auto list = shape_list(shapes);
    py::gil_scoped_release release;
    return std::make_shared<pip::Combination>(pip::combine_general(list, pip::Search::kAll));
  }, py::arg("shapes"), "The general method testing every candidate: the test oracle of combine_indexed.");
  m.def("combine_all_tuples", [](const std::vector<std::shared_ptr<pip::Polyhedron>>& shapes) {
    const auto list = shape_list(shapes);
    py::gil_scoped_release release;
    return std::make_shared<pip::Combination>(
        pip::combine_general(list, pip::Search::kAuto, pip::Weights::kAny, pip::Tuples::kAll));
  }, py::arg("shapes"), "The general method keeping the tuples another one covers: the reference of that rule.");
}

}  // namespace

PYBIND11_MODULE(pipcore, m) {
  m.doc() = "Parameterized Interpolating Polyhedra (Kaul & Rossignac): C(t) = (1-t)·A ⊕ t·B.";
  bind_errors_and_constants(m);
  bind_face_kind(m);
  bind_polyhedron(m);
  bind_boundary(m);
  bind_pip(m);
  bind_combination(m);
  bind_bezier_and_bilinear(m);
  bind_progress(m);
  bind_functions(m);
  bind_measures(m);
  bind_self_intersections(m);
  bind_face_match(m);
  bind_looks(m);
  bind_testing(m);
}
