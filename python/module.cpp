// The `kcgmm` Python module: a thin shell over the public API (include/kcgmm).
//
// NumPy arrays in and out (float64, except point clouds, which are float32 as the
// library stores them); the GIL is released while the library computes; library
// exceptions become Python exceptions (kcgmm.InputError and kcgmm.OptionError are
// ValueErrors, a missing file is also a FileNotFoundError). Pose records are the
// JSON objects of the poses file (schema kcgmm.pose/1) as Python dicts, converted
// through the library's own strict parser so that they are validated exactly as a
// file would be. docs/python.md is the user's reference; kcgmm.pyi the editors'.
#include "responsibilities.hpp"

#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/auto_init.hpp>
#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/export/export.hpp>
#include <kcgmm/vdb/vdb.hpp>

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace py = pybind11;
using namespace pybind11::literals;

namespace kcgmm::python {

namespace {

// ---------------------------------------------------------------------------
// Exceptions

PyObject* g_error = nullptr;               // kcgmm.Error(RuntimeError)
PyObject* g_input_error = nullptr;         // kcgmm.InputError(Error, ValueError)
PyObject* g_option_error = nullptr;        // kcgmm.OptionError(Error, ValueError)
PyObject* g_missing_file_error = nullptr;  // kcgmm.MissingFileError(InputError, FileNotFoundError)

PyObject* new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("kcgmm.") + name;
  // str(e) is always the library's "file:line: reason", also for the OSError
  // subclass (whose own __str__ would print "[Errno 2] None: 'file'").
  py::dict attributes;
  attributes["__str__"] = py::handle(PyExc_BaseException).attr("__str__");
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), attributes.ptr());
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));  // the module holds a reference
  return cls;
}

bool is_missing_file(const InputError& e) {
  const std::string& r = e.reason();
  return r.rfind("no such", 0) == 0 || r.rfind("neither a built-in model", 0) == 0;
}

void raise_input_error(const InputError& e) {
  PyObject* cls = is_missing_file(e) ? g_missing_file_error : g_input_error;
  py::object exc = py::reinterpret_borrow<py::object>(cls)(e.what());
  exc.attr("file") = e.file();
  exc.attr("reason") = e.reason();
  exc.attr("line") = e.line();
  if (cls == g_missing_file_error) {
    exc.attr("errno") = ENOENT;
    exc.attr("filename") = e.file();
  }
  PyErr_SetObject(cls, exc.ptr());
}

void translate_exception(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    raise_input_error(e);
  } catch (const OptionError& e) {
    PyErr_SetString(g_option_error, e.what());
  } catch (const Error& e) {
    PyErr_SetString(g_error, e.what());
  }
}

// ---------------------------------------------------------------------------
// Conversions

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string type_name(py::handle h) { return py::str(py::type::handle_of(h).attr("__name__")); }

template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> as_array(py::handle h, const char* what) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(std::string(what) + " must be an array of numbers, got " + type_name(h));
  }
  return a;
}

// A read-only array (a copy: changing it cannot silently not change the object).
template <typename T>
py::array_t<T> frozen(py::array_t<T> a) {
  a.attr("flags").attr("writeable") = false;
  return a;
}

py::array_t<double> to_numpy(const Vec3& v) {
  py::array_t<double> a(3);
  for (int k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

py::array_t<double> to_numpy(const Mat3& R) {
  py::array_t<double> a({3, 3});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.mutable_at(r, c) = R(r, c);
  return a;
}

Vec3 to_vec3(py::handle h, const std::string& what) {
  const auto a = as_array<double>(h, what.c_str());
  if (a.ndim() != 1 || a.shape(0) != 3) throw py::value_error(what + " must have shape (3,), got " + shape_text(a));
  const Vec3 v(a.at(0), a.at(1), a.at(2));
  if (!v.allFinite()) throw py::value_error(what + " is not finite");
  return v;
}

Mat3 to_rotation(const double* p, const std::string& what) {
  Mat3 R;
  for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = p[k];
  if (!R.allFinite()) throw py::value_error(what + " is not finite");
  if (!so3::is_rotation(R, 1e-4)) {
    std::ostringstream why;
    why << what << " is not a rotation matrix (max |R^T R - I| "
        << (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() << ", det " << R.determinant()
        << "; tolerance 1e-4)";
    throw py::value_error(why.str());
  }
  return so3::project(R);
}

Mat3 to_mat3_rotation(py::handle h, const std::string& what) {
  const auto a = as_array<double>(h, what.c_str());
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw py::value_error(what + " must have shape (3, 3), got " + shape_text(a));
  return to_rotation(a.data(), what);
}

// Points: a kcgmm.PointSet is used as it is; an (N, 3) array is copied once into
// the library's structure-of-arrays float storage (PointSet owns std::vectors, so
// no NumPy memory can be used in place).
PointSet points_from_array(py::handle h, const std::string& source = "points") {
  const auto a = as_array<float>(h, "points");
  if (a.ndim() != 2 || a.shape(1) != 3) throw py::value_error("points must have shape (N, 3), got " + shape_text(a));
  PointSet points;
  points.source = source;
  const std::size_t n = static_cast<std::size_t>(a.shape(0));
  points.x.resize(n);
  points.y.resize(n);
  points.z.resize(n);
  const float* p = a.data();
  for (std::size_t k = 0; k < n; ++k) {
    points.x[k] = p[3 * k];
    points.y[k] = p[3 * k + 1];
    points.z[k] = p[3 * k + 2];
  }
  return points;
}

struct PointsArg {
  std::optional<PointSet> owned;
  const PointSet* points = nullptr;
  const PointSet& get() const { return *points; }
};

PointsArg points_arg(py::handle h) {
  PointsArg arg;
  if (py::isinstance<PointSet>(h)) {
    arg.points = &h.cast<const PointSet&>();
  } else {
    arg.owned = points_from_array(h);
    arg.points = &*arg.owned;
  }
  check_finite(arg.get());
  return arg;
}

void check_pose(const Model& model, const Pose& pose) {
  if (pose.components.size() != model.segments.size())
    throw OptionError("pose has " + std::to_string(pose.components.size()) + " components, model '" + model.name +
                      "' has " + std::to_string(model.segments.size()) + " segments");
}

Pose make_pose(py::handle centers_h, py::handle rotations_h, py::handle weights_h) {
  const auto centers = as_array<double>(centers_h, "centers");
  const auto rotations = as_array<double>(rotations_h, "rotations");
  if (centers.ndim() != 2 || centers.shape(1) != 3)
    throw py::value_error("centers must have shape (K, 3), got " + shape_text(centers));
  const py::ssize_t K = centers.shape(0);
  if (K < 1) throw py::value_error("a pose needs at least one component");
  if (rotations.ndim() != 3 || rotations.shape(0) != K || rotations.shape(1) != 3 || rotations.shape(2) != 3)
    throw py::value_error("rotations must have shape (" + std::to_string(K) + ", 3, 3), got " + shape_text(rotations));
  Pose pose;
  pose.components.resize(K);
  for (py::ssize_t i = 0; i < K; ++i) {
    ComponentState& c = pose.components[i];
    c.mu = Vec3(centers.at(i, 0), centers.at(i, 1), centers.at(i, 2));
    if (!c.mu.allFinite()) throw py::value_error("centers[" + std::to_string(i) + "] is not finite");
    c.R = to_rotation(rotations.data(i, 0, 0), "rotations[" + std::to_string(i) + "]");
  }
  if (weights_h.is_none()) {
    for (auto& c : pose.components) c.pi = 1.0 / double(K);
    return pose;
  }
  const auto weights = as_array<double>(weights_h, "weights");
  if (weights.ndim() != 1 || weights.shape(0) != K)
    throw py::value_error("weights must have shape (" + std::to_string(K) + ",), got " + shape_text(weights));
  double total = 0;
  for (py::ssize_t i = 0; i < K; ++i) {
    const double w = weights.at(i);
    if (!std::isfinite(w) || w < 0) throw py::value_error("weights[" + std::to_string(i) + "] must be finite and >= 0");
    total += w;
  }
  if (!(total > 0)) throw py::value_error("weights sum to zero");
  for (py::ssize_t i = 0; i < K; ++i) pose.components[i].pi = weights.at(i) / total;
  return pose;
}

// ---------------------------------------------------------------------------
// Pose records <-> dicts, through the library's JSON (one validator for files and dicts).

py::object json_module() { return py::module_::import("json"); }

py::dict record_to_dict(const PoseRecord& r) { return json_module().attr("loads")(to_json_line(r)); }

PoseRecord record_from_dict(py::handle h, const std::string& name) {
  if (!py::isinstance<py::dict>(h)) throw py::type_error(name + ": a pose record must be a dict, got " + type_name(h));
  // NumPy arrays and scalars in a record become lists and numbers.
  py::cpp_function fallback([](py::handle o) -> py::object {
    if (py::hasattr(o, "tolist")) return o.attr("tolist")();
    throw py::type_error("cannot write a " + type_name(o) + " into a pose record");
  });
  const std::string text = py::str(json_module().attr("dumps")(h, "default"_a = fallback, "allow_nan"_a = true));
  return parse_pose_json(text, name);
}

// Records from a path (read_poses) or from a sequence of dicts / Poses / (Pose, report).
std::vector<PoseRecord> records_arg(py::handle h, const std::shared_ptr<Model>& model, const std::string& what,
                                    std::string& name) {
  if (py::isinstance<py::str>(h) || py::hasattr(h, "__fspath__")) {
    name = py::str(py::module_::import("os").attr("fspath")(h));
    py::gil_scoped_release release;
    return read_poses(name);
  }
  if (!py::isinstance<py::sequence>(h) && !py::hasattr(h, "__iter__"))
    throw py::type_error(what + " must be a path or a list of pose records, got " + type_name(h));
  name = what;
  std::vector<PoseRecord> records;
  long index = 0;
  for (py::handle item : py::iter(h)) {
    const std::string where = what + "[" + std::to_string(index) + "]";
    py::handle pose_h = item;
    long frame = index;
    if (py::isinstance<py::tuple>(item) && py::len(item) == 2 && py::isinstance<Pose>(item[py::int_(0)])) {
      pose_h = item[py::int_(0)];
      py::handle report = item[py::int_(1)];
      if (py::isinstance<py::dict>(report) && report.contains("frame")) frame = report["frame"].cast<long>();
    }
    if (py::isinstance<Pose>(pose_h)) {
      if (!model) throw py::type_error(where + " is a Pose: pass model= to turn poses into records");
      const Pose& pose = pose_h.cast<const Pose&>();
      check_pose(*model, pose);
      records.push_back(make_record(*model, pose, frame));
    } else {
      records.push_back(record_from_dict(item, where));
    }
    ++index;
  }
  return records;
}

// ---------------------------------------------------------------------------
// Models

py::dict shape_dict(const Shape& s) {
  static const char* types[] = {"cylinder", "ellipsoid", "box"};
  py::dict d;
  d["type"] = types[static_cast<int>(s.type)];
  d["half_extents"] = to_numpy(s.half_extents);
  if (s.type == ShapeType::cylinder) d["axis"] = std::string(1, "xyz"[s.axis]);
  d["volume"] = s.volume();
  return d;
}

py::list segments_info(const Model& model) {
  py::list out;
  for (const Segment& s : model.segments) {
    py::dict d;
    d["name"] = s.name;
    d["shape"] = shape_dict(s.shape);
    d["second_moments"] = to_numpy(s.lambda);
    out.append(d);
  }
  return out;
}

py::list joints_info(const Model& model) {
  py::list out;
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    py::dict d;
    d["name"] = J.name;
    d["type"] = to_string(J.type);
    d["dof"] = degrees_of_freedom(J.type);
    d["head"] = model.segments.at(J.head).name;
    d["tail"] = model.segments.at(J.tail).name;
    d["head_anchor"] = to_numpy(J.a_head);
    d["tail_anchor"] = to_numpy(J.a_tail);
    if (J.type != JointType::spherical) {
      d["head_axis"] = to_numpy(J.q_head);
      d["tail_axis"] = to_numpy(J.q_tail);
    }
    d["sigma_position"] = J.sigma_position;
    d["sigma_axis"] = J.sigma_axis;
    d["angle_names"] = angle_names(model, j);
    py::list range;
    for (const auto& r : J.range) range.append(py::make_tuple(r[0] * 180.0 / M_PI, r[1] * 180.0 / M_PI));
    d["range_deg"] = range;
    out.append(d);
  }
  return out;
}

py::dict named_points_dict(const Model& model, const Pose& pose) {
  py::dict d;
  for (const auto& [name, p] : named_points(model, pose)) d[py::str(name)] = to_numpy(p);
  return d;
}

// ---------------------------------------------------------------------------
// Fitting

// Every option of EmOptions, TrackOptions and FrameReadOptions is a keyword of
// fit()/objective() (the EM ones) and track() (all), its default the library's
// (default_options()): one table, so a field the library adds is one line here
// and no default is copied.
struct Options {
  TrackOptions track;
  FrameReadOptions read;
};

struct Keyword {
  const char* name;
  bool em;  // an EmOptions field (fit, objective); else tracking or reading (track only)
  std::function<void(Options&, py::handle)> set;
  std::function<py::object(const Options&)> get;
};

#define KCGMM_FIELD(key, em, member)                                                                  \
  Keyword {                                                                                           \
    key, em, [](Options& o, py::handle v) { o.member = v.cast<std::decay_t<decltype(o.member)>>(); }, \
        [](const Options& o) { return py::cast(o.member); }                                           \
  }

const std::vector<Keyword>& keywords() {
  static const std::vector<Keyword> table = {
      {"m_step", true, [](Options& o, py::handle v) { o.track.em.m_step = parse_m_step(v.cast<std::string>()); },
       [](const Options& o) { return py::cast(o.track.em.m_step == MStep::paper ? "paper" : "default"); }},
      KCGMM_FIELD("max_iterations", true, track.em.max_iterations),
      KCGMM_FIELD("tolerance", true, track.em.tolerance),
      KCGMM_FIELD("parameter_tolerance", true, track.em.parameter_tolerance),
      {"acceleration", true,
       [](Options& o, py::handle v) { o.track.em.acceleration = parse_acceleration(v.cast<std::string>()); },
       [](const Options& o) { return py::cast(std::string(to_string(o.track.em.acceleration))); }},
      KCGMM_FIELD("constraint_weight", true, track.em.constraint_weight),
      KCGMM_FIELD("update_weights", true, track.em.update_weights),
      KCGMM_FIELD("threads", true, track.em.threads),
      KCGMM_FIELD("paper_orientation_steps", true, track.em.paper_orientation_steps),
      KCGMM_FIELD("gauss_newton_steps", true, track.em.gauss_newton_steps),
      KCGMM_FIELD("joint_limit_sigma", true, track.em.joint_limit_sigma),
      KCGMM_FIELD("temporal_sigma", true, track.em.temporal_sigma),
      KCGMM_FIELD("outlier_weight", true, track.em.outlier_weight),
      KCGMM_FIELD("estimate_outlier_weight", true, track.em.estimate_outlier_weight),
      KCGMM_FIELD("outlier_with_paper_m_step", true, track.em.outlier_with_paper_m_step),
      KCGMM_FIELD("first_frame", false, track.first_frame),
      KCGMM_FIELD("max_frames", false, track.max_frames),
      KCGMM_FIELD("frame_rate", false, track.frame_rate),
      KCGMM_FIELD("motion_prediction", false, track.motion_prediction),
      KCGMM_FIELD("full_fit_when_lost", false, track.full_fit_when_lost),
      KCGMM_FIELD("lost_min_explained", false, track.lost_rule.min_explained),
      KCGMM_FIELD("lost_max_limit", false, track.lost_rule.max_limit_displacement),
      KCGMM_FIELD("lost_min_support", false, track.lost_rule.min_support),
      KCGMM_FIELD("recovery", false, track.recovery.enabled),
      KCGMM_FIELD("recovery_drop_per_point", false, track.recovery.drop_per_point),
      KCGMM_FIELD("recovery_window", false, track.recovery.window),
      KCGMM_FIELD("recovery_check_first", false, track.recovery.check_first),
      KCGMM_FIELD("recovery_check_every", false, track.recovery.check_every),
      KCGMM_FIELD("recovery_lookahead", false, track.recovery.lookahead),
      KCGMM_FIELD("recovery_on_lost", false, track.recovery.on_lost),
      KCGMM_FIELD("recovery_lost_every", false, track.recovery.lost_every),
      KCGMM_FIELD("recovery_look_alikes", false, track.recovery.look_alikes),
      KCGMM_FIELD("recovery_hull_search", false, track.recovery.hull_search),
      KCGMM_FIELD("recovery_hull_every", false, track.recovery.hull_every),
      KCGMM_FIELD("recovery_turns_deg", false, track.recovery.turns_deg),
      KCGMM_FIELD("recovery_min_gain", false, track.recovery.min_gain_per_point),
      KCGMM_FIELD("limb_search", false, track.limb_search.enabled),
      KCGMM_FIELD("limb_twists_deg", false, track.limb_search.twists_deg),
      KCGMM_FIELD("limb_min_support", false, track.limb_search.min_support),
      KCGMM_FIELD("limb_min_unexplained", false, track.limb_search.min_unexplained),
      KCGMM_FIELD("limb_every", false, track.limb_search.every),
      KCGMM_FIELD("limb_search_at_loss", false, track.limb_search.at_loss),
      KCGMM_FIELD("limb_min_gain", false, track.limb_search.min_gain_per_point),
      KCGMM_FIELD("limb_min_gain_silhouettes", false, track.limb_search.min_gain_with_images),
      KCGMM_FIELD("max_points", false, read.max_points),
      KCGMM_FIELD("voxel_size", false, read.voxel_size),
  };
  return table;
}

#undef KCGMM_FIELD

// The options of `kwargs` over the library's defaults, validated; an unknown
// keyword is a TypeError as for any Python function.
Options options_from(const py::kwargs& kwargs, bool tracking, const char* function) {
  Options o;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const auto& table = keywords();
    const auto k = std::find_if(table.begin(), table.end(), [&](const Keyword& w) { return name == w.name; });
    if (k == table.end() || (!k->em && !tracking))
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + name + "'");
    try {
      k->set(o, value);
    } catch (const py::cast_error&) {
      throw py::type_error(std::string(function) + "(): " + name + " = " + py::repr(value).cast<std::string>() +
                           ": expected " + py::str(py::type::of(k->get(Options{}))).cast<std::string>());
    }
  }
  if (const std::string why = tracking ? o.track.validate() : o.track.em.validate(); !why.empty())
    throw OptionError(why);
  if (tracking)
    if (const std::string why = o.read.validate(); !why.empty()) throw OptionError(why);
  return o;
}

// "m_step='default', max_iterations=100, ...": the keywords and their defaults,
// for the docstrings.
std::string keyword_list(bool tracking) {
  const Options defaults;
  std::string out;
  for (const Keyword& k : keywords())
    if (k.em || tracking)
      out += (out.empty() ? "" : ", ") + std::string(k.name) + "=" + py::repr(k.get(defaults)).cast<std::string>();
  return out;
}

py::dict report_dict(const Model& model, const EmReport& r) {
  py::dict d;
  d["iterations"] = r.iterations;
  d["converged"] = r.converged;
  d["objective"] = r.objective;
  d["log_likelihood"] = r.log_likelihood;
  d["log_prior"] = r.log_prior;
  d["objective_history"] =
      py::array_t<double>(static_cast<py::ssize_t>(r.objective_history.size()), r.objective_history.data());
  py::dict residuals;
  for (std::size_t j = 0; j < r.residuals.size() && j < model.joints.size(); ++j)
    residuals[py::str(model.joints[j].name)] =
        py::dict("position"_a = r.residuals[j].position, "axis"_a = r.residuals[j].axis);
  d["residuals"] = residuals;
  d["warnings"] = r.warnings;
  d["seconds"] = r.seconds;
  return d;
}

// Frames handed in as Python objects (arrays or PointSets), converted one at a
// time when the tracker asks for them (it runs without the GIL).
class PythonFrameSource : public FrameSource {
 public:
  // max_points as FrameReadOptions::max_points does for frame files.
  PythonFrameSource(py::list frames, std::size_t max_points)
      : frames_(std::move(frames)), size_(py::len(frames_)), max_points_(max_points) {}
  ~PythonFrameSource() override {
    py::gil_scoped_acquire gil;
    frames_ = py::list();
  }
  std::size_t size() const override { return size_; }
  std::string name(std::size_t index) const override { return "frames[" + std::to_string(index) + "]"; }
  PointSet load(std::size_t index) const override {
    py::gil_scoped_acquire gil;
    py::handle h = frames_[index];
    PointSet points = py::isinstance<PointSet>(h) ? h.cast<const PointSet&>() : points_from_array(h, name(index));
    return max_points_ > 0 ? subsample_points(points, max_points_) : points;
  }

 private:
  py::list frames_;
  std::size_t size_, max_points_;
};

bool is_path(py::handle h) { return py::isinstance<py::str>(h) || py::hasattr(h, "__fspath__"); }
std::string fspath(py::handle h) { return py::str(py::module_::import("os").attr("fspath")(h)); }

std::unique_ptr<FrameSource> frame_source(py::handle frames, const FrameReadOptions& read) {
  if (is_path(frames)) {
    const std::string path = fspath(frames);
    py::gil_scoped_release release;
    return open_frames(path, read);
  }
  if (!py::hasattr(frames, "__iter__"))
    throw py::type_error("frames must be a directory, a glob, or a list of paths or (N, 3) arrays; got " +
                         type_name(frames));
  py::list items;
  for (py::handle item : py::iter(frames)) items.append(item);
  bool all_paths = py::len(items) > 0;
  for (py::handle item : items) all_paths = all_paths && is_path(item);
  if (all_paths) {
    std::vector<std::string> paths;
    for (py::handle item : items) paths.push_back(fspath(item));
    return std::make_unique<FileFrameSource>(std::move(paths), read);
  }
  return std::make_unique<PythonFrameSource>(std::move(items), read.max_points);
}

}  // namespace

}  // namespace kcgmm::python

PYBIND11_MODULE(kcgmm, m) {
  using namespace kcgmm;
  using namespace kcgmm::python;
  register_vdb_frames();  // .vdb frames, as the command line
  m.doc() =
      "Kinematically constrained Gaussian mixture (Cheng & Trivedi): fit an articulated body\n"
      "model to 3-D points (voxel centres), track sequences, evaluate against truth.\n"
      "Units: metres and degrees. See docs/python.md.";
  m.attr("__version__") = "0.1.0";
  m.attr("POSE_SCHEMA") = kPoseSchema;

  g_error = new_exception(m, "Error", py::make_tuple(py::handle(PyExc_RuntimeError)),
                          "Base of the errors raised by the kcgmm library.");
  g_input_error = new_exception(m, "InputError", py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)),
                                "Bad input (a missing, malformed or out-of-range file or array). str() is "
                                "'file:line: reason'; attributes file, reason, line (0 when unknown).");
  g_option_error = new_exception(m, "OptionError", py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)),
                                 "An invalid option (str() names the field and why).");
  g_missing_file_error = new_exception(
      m, "MissingFileError", py::make_tuple(py::handle(g_input_error), py::handle(PyExc_FileNotFoundError)),
      "An InputError for a file (or built-in model) that does not exist; also a FileNotFoundError.");
  py::register_exception_translator(&translate_exception);

  // ---- PointSet
  py::class_<PointSet>(m, "PointSet",
                       "One frame of points in the library's own storage (structure of arrays, float32, metres).\n"
                       "Passing a PointSet to fit/e_step/log_likelihood avoids converting an array each call.")
      .def(py::init([](py::handle points, double voxel_size, const std::string& source) {
             PointSet p = points_from_array(points, source.empty() ? "points" : source);
             if (!(voxel_size >= 0) || !std::isfinite(voxel_size))
               throw py::value_error("voxel_size must be finite and >= 0");
             p.voxel_size = voxel_size;
             check_finite(p);
             return p;
           }),
           "points"_a, "voxel_size"_a = 0.0, "source"_a = "",
           "Copies an (N, 3) array (any real dtype; converted to float32) into structure-of-arrays storage.")
      .def("__len__", &PointSet::size)
      .def_property_readonly(
          "x",
          [](py::object self) {
            const auto& p = self.cast<const PointSet&>();
            return frozen(py::array_t<float>(p.x.size(), p.x.data(), self));
          },
          "x coordinates, a read-only float32 view (no copy).")
      .def_property_readonly(
          "y",
          [](py::object self) {
            const auto& p = self.cast<const PointSet&>();
            return frozen(py::array_t<float>(p.y.size(), p.y.data(), self));
          },
          "y coordinates, a read-only float32 view (no copy).")
      .def_property_readonly(
          "z",
          [](py::object self) {
            const auto& p = self.cast<const PointSet&>();
            return frozen(py::array_t<float>(p.z.size(), p.z.data(), self));
          },
          "z coordinates, a read-only float32 view (no copy).")
      .def(
          "to_numpy",
          [](const PointSet& p) {
            py::array_t<float> a({static_cast<py::ssize_t>(p.size()), py::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t n = 0; n < p.size(); ++n) {
              w(n, 0) = p.x[n];
              w(n, 1) = p.y[n];
              w(n, 2) = p.z[n];
            }
            return a;
          },
          "The points as a new (N, 3) float32 array.")
      .def_readonly("voxel_size", &PointSet::voxel_size, "Voxel edge length (m); 0 when the points are not a grid.")
      .def_readonly("source", &PointSet::source, "Where the points came from (for messages).")
      .def("__repr__", [](const PointSet& p) {
        return "PointSet(" + std::to_string(p.size()) + " points" +
               (p.source.empty() ? "" : ", source='" + p.source + "'") + ")";
      });

  // ---- Pose
  py::class_<Pose>(m, "Pose",
                   "The state of every component: centres (K, 3) in metres, rotations (K, 3, 3) world from\n"
                   "segment frame, mixing weights (K,). Arrays returned are read-only copies.")
      .def(py::init(&make_pose), "centers"_a, "rotations"_a, "weights"_a = py::none(),
           "A pose from arrays. Rotations are checked (tolerance 1e-4) and projected onto SO(3);\n"
           "weights must be >= 0 and are normalised to sum to 1 (None: uniform).")
      .def("__len__", [](const Pose& p) { return p.components.size(); })
      .def_property_readonly(
          "centers",
          [](const Pose& p) {
            py::array_t<double> a({static_cast<py::ssize_t>(p.components.size()), py::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < p.components.size(); ++i)
              for (int k = 0; k < 3; ++k) w(i, k) = p.components[i].mu[k];
            return frozen(a);
          },
          "Component centres μ_i, (K, 3) float64, metres (read-only copy).")
      .def_property_readonly(
          "rotations",
          [](const Pose& p) {
            py::array_t<double> a({static_cast<py::ssize_t>(p.components.size()), py::ssize_t(3), py::ssize_t(3)});
            auto w = a.mutable_unchecked<3>();
            for (std::size_t i = 0; i < p.components.size(); ++i)
              for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) w(i, r, c) = p.components[i].R(r, c);
            return frozen(a);
          },
          "Component rotations R_i, (K, 3, 3) float64 (read-only copy).")
      .def_property_readonly(
          "weights",
          [](const Pose& p) {
            py::array_t<double> a(static_cast<py::ssize_t>(p.components.size()));
            for (std::size_t i = 0; i < p.components.size(); ++i) a.mutable_at(i) = p.components[i].pi;
            return frozen(a);
          },
          "Mixing weights π_i, (K,) float64 (read-only copy).")
      .def(
          "covariances",
          [](const Pose& p, const Model& model) {
            check_pose(model, p);
            py::array_t<double> a({static_cast<py::ssize_t>(p.components.size()), py::ssize_t(3), py::ssize_t(3)});
            auto w = a.mutable_unchecked<3>();
            for (std::size_t i = 0; i < p.components.size(); ++i) {
              const Mat3 S = p.components[i].R * model.segments[i].lambda.asDiagonal() * p.components[i].R.transpose();
              for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) w(i, r, c) = S(r, c);
            }
            return a;
          },
          "model"_a, "Σ_i = R_i Λ_i R_iᵀ for every component, (K, 3, 3) float64 (m²).")
      .def(
          "joint_positions",
          [](const Pose& p, const Model& model) {
            check_pose(model, p);
            return named_points_dict(model, p);
          },
          "model"_a, "Every joint and site of the model by name -> position (3,) in metres.")
      .def("copy", [](const Pose& p) { return Pose(p); })
      .def("__copy__", [](const Pose& p) { return Pose(p); })
      .def(
          "__deepcopy__", [](const Pose& p, py::handle) { return Pose(p); }, "memo"_a)
      .def(py::pickle(
          [](py::object self) {
            return py::make_tuple(self.attr("centers"), self.attr("rotations"), self.attr("weights"));
          },
          [](py::tuple t) {
            if (t.size() != 3) throw py::value_error("invalid Pose state");
            return make_pose(t[0], t[1], t[2]);
          }))
      .def("__repr__", [](const Pose& p) { return "Pose(" + std::to_string(p.components.size()) + " components)"; });

  // ---- Model
  py::class_<Model, std::shared_ptr<Model>>(m, "Model", "An articulated body model (constant; a fit changes a Pose).")
      .def_readonly("name", &Model::name)
      .def_property_readonly("num_segments", &Model::num_segments)
      .def_property_readonly("num_joints", &Model::num_joints)
      .def_property_readonly("num_dof", &Model::degrees_of_freedom, "6 for the root plus each joint's.")
      .def_property_readonly(
          "root", [](const Model& md) { return md.segments.at(md.root).name; },
          "Name of the root segment (the 6 free DOF).")
      .def_property_readonly(
          "segment_names",
          [](const Model& md) {
            std::vector<std::string> n;
            for (const auto& s : md.segments) n.push_back(s.name);
            return n;
          },
          "Segment (component) names in component order.")
      .def_property_readonly("joint_names",
                             [](const Model& md) {
                               std::vector<std::string> n;
                               for (const auto& j : md.joints) n.push_back(j.name);
                               return n;
                             })
      .def_property_readonly("site_names",
                             [](const Model& md) {
                               std::vector<std::string> n;
                               for (const auto& s : md.sites) n.push_back(s.name);
                               return n;
                             })
      .def_property_readonly("segments", &segments_info,
                             "Per segment: name, shape {type, half_extents, axis, volume}, second_moments (Λ_i, m²).")
      .def_property_readonly("joints", &joints_info,
                             "Per joint: name, type, dof, head, tail, head_anchor, tail_anchor, head_axis/tail_axis\n"
                             "(not for spherical), sigma_position, sigma_axis, angle_names, range_deg.")
      .def_property_readonly(
          "rest_centers",
          [](const Model& md) {
            py::array_t<double> a({static_cast<py::ssize_t>(md.rest_centers.size()), py::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < md.rest_centers.size(); ++i)
              for (int k = 0; k < 3; ++k) w(i, k) = md.rest_centers[i][k];
            return a;
          },
          "Rest-pose centre of every segment (K, 3), model frame, metres.")
      .def(
          "rest_pose",
          [](const Model& md, py::handle rotation, py::handle translation) {
            const Mat3 R = rotation.is_none() ? Mat3::Identity() : to_mat3_rotation(rotation, "rotation");
            const Vec3 t = translation.is_none() ? Vec3::Zero() : to_vec3(translation, "translation");
            return rest_pose(md, R, t);
          },
          "rotation"_a = py::none(), "translation"_a = py::none(),
          "The rest pose moved rigidly: x_world = rotation @ x_model + translation; weights by volume.")
      .def("__repr__", [](const Model& md) {
        return "Model('" + md.name + "', " + std::to_string(md.num_segments()) + " segments, " +
               std::to_string(md.num_joints()) + " joints, " + std::to_string(md.degrees_of_freedom()) + " DOF)";
      });

  m.def(
      "load_model",
      [](py::handle name_or_path) {
        const std::string s = is_path(name_or_path) ? fspath(name_or_path) : name_or_path.cast<std::string>();
        return std::make_shared<Model>(resolve_model(s));
      },
      "name_or_path"_a,
      "A built-in model by name ('hand', 'body', ...) or a model file (YAML). Raises MissingFileError\n"
      "(a FileNotFoundError) when neither exists, InputError naming file:line for a bad file.");
  m.def(
      "parse_model",
      [](const std::string& text, const std::string& name) { return std::make_shared<Model>(parse_model(text, name)); },
      "text"_a, "name"_a = "<model>", "A model from YAML text (name is used in error messages).");
  m.def("builtin_model_names", &builtin_model_names, "Names load_model accepts without a path.");

  // ---- Kinematics
  m.def(
      "forward_kinematics",
      [](const Model& md, py::handle angles, py::handle root_rotation, py::handle root_center) {
        JointAngles q = zero_angles(md);
        if (!root_rotation.is_none()) q.root_rotation = to_mat3_rotation(root_rotation, "root_rotation");
        if (!root_center.is_none()) q.root_center = to_vec3(root_center, "root_center");
        if (!angles.is_none()) {
          if (!py::isinstance<py::dict>(angles))
            throw py::type_error("angles must be a dict joint name -> angles (degrees)");
          for (auto [key, value] : angles.cast<py::dict>()) {
            const std::string name = py::str(key);
            const int j = md.joint_index(name);
            if (j < 0) throw py::value_error("model '" + md.name + "' has no joint '" + name + "'");
            const auto a = as_array<double>(value, ("angles['" + name + "']").c_str());
            const int dof = degrees_of_freedom(md.joints[j].type);
            if (a.ndim() > 1 || a.size() != dof)
              throw py::value_error("angles['" + name + "']: a " + std::string(to_string(md.joints[j].type)) +
                                    " joint has " + std::to_string(dof) + " angle(s), got shape " + shape_text(a));
            for (int k = 0; k < dof; ++k) {
              const double deg = a.data()[k];
              if (!std::isfinite(deg)) throw py::value_error("angles['" + name + "'] is not finite");
              q.angles[j][k] = deg * M_PI / 180.0;
            }
          }
        }
        return forward_kinematics(md, q);
      },
      "model"_a, "angles"_a = py::none(), "root_rotation"_a = py::none(), "root_center"_a = py::none(),
      "The pose at the given joint angles (dict joint name -> angles in degrees, see Model.joints[j]\n"
      "['angle_names']; missing joints are 0), root rotation and root centre (default: rest centre).\n"
      "Every constraint holds exactly.");
  m.def(
      "joint_angles",
      [](const Model& md, const Pose& pose) {
        check_pose(md, pose);
        const JointAngles q = joint_angles(md, pose);
        py::dict d;
        for (int j = 0; j < md.num_joints(); ++j) {
          py::array_t<double> a(static_cast<py::ssize_t>(q.angles[j].size()));
          for (std::size_t k = 0; k < q.angles[j].size(); ++k) a.mutable_at(k) = q.angles[j][k] * 180.0 / M_PI;
          d[py::str(md.joints[j].name)] = a;
        }
        return py::make_tuple(d, to_numpy(q.root_rotation), to_numpy(q.root_center));
      },
      "model"_a, "pose"_a,
      "Least-squares joint angles of a pose: (dict joint name -> degrees, root_rotation, root_center).");

  // ---- Points
  m.def(
      "read_frame",
      [](py::handle path, std::size_t max_points, double voxel_size) {
        FrameReadOptions o;
        o.max_points = max_points;
        o.voxel_size = voxel_size;
        const std::string p = fspath(path);
        py::gil_scoped_release release;
        return read_frame(p, o);
      },
      "path"_a, "max_points"_a = 0, "voxel_size"_a = 0.0,
      "One frame file (.binvox, ...) as a PointSet; max_points > 0 subsamples deterministically.");

  // ---- Fitting
  m.def(
      "fit",
      [](const Model& md, py::handle points, const Pose& start, const py::kwargs& kwargs) {
        const EmOptions o = options_from(kwargs, false, "fit").track.em;
        check_pose(md, start);
        const PointsArg pts = points_arg(points);
        Pose pose = start;
        EmReport report;
        {
          py::gil_scoped_release release;
          report = fit(md, pts.get(), pose, o);
        }
        return py::make_tuple(pose, report_dict(md, report));
      },
      "model"_a, "points"_a, "pose"_a,
      ("EM from `pose` on one frame of points ((N, 3) array or PointSet). Returns (new Pose, report)\n"
       "with report keys iterations, converged, objective, log_likelihood, log_prior,\n"
       "objective_history (array, F_0 first), residuals {joint: {position, axis}}, warnings, seconds.\n"
       "The GIL is released while EM runs. Keywords: every EmOptions field, the library's defaults:\n" +
       keyword_list(false))
          .c_str());

  m.def(
      "e_step",
      [](const Model& md, py::handle points, const Pose& pose, int threads) {
        check_pose(md, pose);
        if (threads < 0) throw OptionError("threads must be >= 0");
        const PointsArg pts = points_arg(points);
        const std::size_t N = pts.get().size(), K = md.segments.size();
        if (K > 0 && N > std::numeric_limits<py::ssize_t>::max() / sizeof(double) / K)
          throw py::value_error("N x K responsibilities do not fit in memory");
        py::array_t<double> alpha({static_cast<py::ssize_t>(N), static_cast<py::ssize_t>(K)});
        double* out = alpha.mutable_data();
        double ll;
        {
          py::gil_scoped_release release;
          ll = responsibilities(md, pts.get(), pose, out, threads);
        }
        return py::make_tuple(alpha, ll);
      },
      "model"_a, "points"_a, "pose"_a, py::kw_only(), "threads"_a = 0,
      "The E-step (eq. 9) in double precision: (responsibilities (N, K) float64, rows sum to 1;\n"
      "log-likelihood Σ_n ln Σ_i π_i N(y_n | μ_i, R_i Λ_i R_iᵀ)).");

  m.def(
      "log_likelihood",
      [](const Model& md, py::handle points, const Pose& pose, int threads) {
        check_pose(md, pose);
        if (threads < 0) throw OptionError("threads must be >= 0");
        const PointsArg pts = points_arg(points);
        py::gil_scoped_release release;
        return penalized_log_likelihood(md, pts.get(), pose, 0.0, threads).log_likelihood;
      },
      "model"_a, "points"_a, "pose"_a, py::kw_only(), "threads"_a = 0,
      "The data log-likelihood as EM computes it (the library's float32 E-step, double sums).");

  m.def(
      "objective",
      [](const Model& md, py::handle points, const Pose& pose, const py::kwargs& kwargs) {
        const EmOptions o = options_from(kwargs, false, "objective").track.em;
        check_pose(md, pose);
        // F as fit() reports it: the joint limits with fit's σ (off with the paper's
        // M-step). The outlier component and the temporal prior (which needs the
        // previous frame) are not terms of penalized_log_likelihood: refused, not
        // left out silently.
        if (o.effective_outlier_weight() > 0)
          throw OptionError("objective(): the outlier component is not part of this objective (outlier_weight = 0)");
        if (o.m_step == MStep::gauss_newton && o.temporal_sigma > 0)
          throw OptionError("objective(): the temporal prior needs the previous frame (temporal_sigma = 0)");
        const PointsArg pts = points_arg(points);
        ObjectiveTerms t;
        {
          py::gil_scoped_release release;
          t = penalized_log_likelihood(md, pts.get(), pose, o.constraint_weight, o.threads,
                                       o.effective_joint_limit_sigma());
        }
        return py::dict("objective"_a = t.total(), "log_likelihood"_a = t.log_likelihood, "log_prior"_a = t.log_prior);
      },
      "model"_a, "points"_a, "pose"_a,
      "The penalised log-likelihood F of eq. 6/8 as fit() reports it (its joint-limit term included):\n"
      "{objective, log_likelihood, log_prior}. Keywords: fit()'s, with the same defaults.");

  // The docstring counts the EmOptions keywords from the table (they come first).
  static const std::string default_options_doc = [] {
    std::size_t em = 0;
    while (em < keywords().size() && keywords()[em].em) ++em;
    return "{keyword: default} of fit(), objective() and track() (the first " + std::to_string(em) +
           ", EmOptions', are fit's): the\nlibrary's EmOptions, TrackOptions and FrameReadOptions defaults.";
  }();
  m.def(
      "default_options",
      [] {
        const Options defaults;
        py::dict d;
        for (const Keyword& k : keywords()) d[py::str(k.name)] = k.get(defaults);
        return d;
      },
      default_options_doc.c_str());

  m.def(
      "joint_residuals",
      [](const Model& md, const Pose& pose) {
        check_pose(md, pose);
        const std::vector<JointResidual> r = joint_residuals(md, pose);
        py::dict d;
        for (std::size_t j = 0; j < r.size(); ++j)
          d[py::str(md.joints[j].name)] = py::dict("position"_a = r[j].position, "axis"_a = r[j].axis);
        return d;
      },
      "model"_a, "pose"_a, "Constraint residuals per joint: {position: ‖c_s‖ (m), axis: |c_h| or ‖c_r‖}.");

  // ---- Tracking
  m.def(
      "track",
      [](std::shared_ptr<Model> md, py::handle frames, const Pose& start, py::handle out, py::handle on_frame,
         py::handle cameras, py::handle silhouettes, py::handle joints, py::handle joints_pose, py::handle later_joints,
         const std::string& convention_sides, const py::kwargs& kwargs) {
        if (convention_sides != "pooled" && convention_sides != "own")
          throw OptionError("track: convention_sides= is 'pooled' or 'own', not '" + convention_sides + "'");
        JointConventionOptions sides;
        sides.pool_sides = convention_sides == "pooled";
        const Options options = options_from(kwargs, true, "track");
        TrackOptions o = options.track;
        const FrameReadOptions& read = options.read;
        check_pose(*md, start);
        std::map<std::string, Vec3> init_joints;
        if (!joints.is_none())
          for (const auto& [name, p] : joints.cast<py::dict>())
            init_joints[py::str(name)] = to_vec3(p, "joints['" + std::string(py::str(name)) + "']");
        if (!joints_pose.is_none() && joints.is_none())
          throw OptionError("track: joints_pose= is the pose the joints= convention is measured from: give joints=");
        std::map<std::size_t, std::map<std::string, Vec3>> later;
        if (!later_joints.is_none()) {
          if (joints.is_none())
            throw OptionError("track: later_joints= are more frames of the joints= init: give joints=");
          for (const auto& [k, frame] : later_joints.cast<py::dict>()) {
            const long at = k.cast<long>();
            if (at < 1) throw OptionError("track: later_joints= keys are frames after the init's first, from 1");
            for (const auto& [name, p] : frame.cast<py::dict>())
              later[std::size_t(at)][py::str(name)] =
                  to_vec3(p, "later_joints[" + std::to_string(at) + "]['" + std::string(py::str(name)) + "']");
          }
        }
        const Pose convention_from = joints_pose.is_none() ? start : joints_pose.cast<Pose>();
        check_pose(*md, convention_from);
        if (!on_frame.is_none() && !PyCallable_Check(on_frame.ptr())) throw py::type_error("on_frame must be callable");
        if (cameras.is_none() != silhouettes.is_none())
          throw OptionError("track: cameras= and silhouettes= go together (the masks the frames were carved from)");
        const std::string out_path = out.is_none() ? std::string() : fspath(out);
        std::unique_ptr<FrameSource> source = frame_source(frames, read);
        // The limb search's silhouette agreement, as `kcgmm track --cameras --silhouettes`.
        if (!cameras.is_none())
          o.image_agreement =
              silhouette_agreement_from_folder(*md, read_camera_files(fspath(cameras)), fspath(silhouettes), *source);
        py::list results;
        py::object logger = py::module_::import("logging").attr("getLogger")("kcgmm");
        std::map<std::string, std::size_t> kinds;  // warnings by kind, how often
        if (!init_joints.empty()) {
          // The init's convention, as `kcgmm track --joint-convention init` (joint_convention.hpp).
          {
            py::gil_scoped_release release;
            o.joint_convention =
                joint_convention_from_init(*md, *source, convention_from, o, init_joints, sides, later);
          }
          logger.attr("info")("%s", describe(*md, o.joint_convention));
        }
        {
          py::gil_scoped_release release;
          // With out=, each record is written (and flushed) by track_to_file, as `kcgmm track` writes it.
          const FrameCallback per_frame = [&](const FrameResult& r) {
            py::gil_scoped_acquire gil;
            py::dict report = report_dict(*md, r.report);
            report["frame"] = r.index;
            report["name"] = r.name;
            report["empty"] = r.empty;
            report["points"] = r.num_points;
            // The tracker's own judgement, as in the poses file's record (quality.hpp).
            report["lost"] = r.quality.lost;
            report["lost_reason"] = r.quality.lost_reason;
            report["recovered"] = r.recovered;
            report["recovery"] = r.recovery;
            py::dict record = record_to_dict(make_record(*md, r, static_cast<long>(r.index), o.joint_convention));
            if (record.contains("quality")) report["quality"] = record["quality"];
            report["joints"] = record["joints"];  // the record's: in the joints= convention when given
            logger.attr("debug")("%s: %d points, %d iterations, objective %.6g", r.name, r.num_points,
                                 r.report.iterations, r.report.objective);
            for (const auto& w : r.report.warnings) {
              // A kind seen before (warning_kind) goes to debug and is counted, as on the command line.
              std::size_t& seen = kinds[warning_kind(w)];
              const char* level = w.rfind("not converged", 0) == 0 ? "info" : seen > 0 ? "debug" : "warning";
              logger.attr(level)("%s: %s", r.name, w);
              ++seen;
            }
            py::object pose = py::cast(r.pose);
            results.append(py::make_tuple(pose, report));
            if (!on_frame.is_none()) on_frame(pose, report);
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C between frames
          };
          if (out_path.empty()) track(*md, *source, start, o, per_frame);
          else track_to_file(*md, *source, start, o, out_path, per_frame);
        }
        {
          // The source may hold Python objects: release it with the GIL held.
          source.reset();
        }
        for (const auto& [kind, count] : kinds)
          if (count > 1 && kind.rfind("not converged", 0) != 0)
            logger.attr("warning")("repeated %d times: %s", count - 1, kind);
        return results;
      },
      "model"_a, "frames"_a, "init_pose"_a, "out"_a = py::none(), py::kw_only(), "on_frame"_a = py::none(),
      "cameras"_a = py::none(), "silhouettes"_a = py::none(), "joints"_a = py::none(), "joints_pose"_a = py::none(),
      "later_joints"_a = py::none(), "convention_sides"_a = "pooled",
      ("Tracks a sequence, each frame's EM starting from the previous estimate. frames: a directory,\n"
       "glob or frame file; a list of frame files; or a list of (N, 3) arrays / PointSets. Returns a list\n"
       "of (Pose, report) per frame (report as fit's plus frame, name, empty, points, the tracker's\n"
       "lost flag with lost_reason, recovered and recovery, and quality: the poses file's quality block). With out= "
       "every\n"
       "frame is appended to that JSON-lines poses file as soon as it is done. on_frame(pose, report)\n"
       "is called after each frame. cameras= (a calibration file) with silhouettes= (the masks the\n"
       "frames were carved from, DIR/<camera>/<frame stem>.png): the limb search's silhouette check,\n"
       "as `kcgmm track --cameras --silhouettes`. joints= (an init's joints {name: xyz}, e.g.\n"
       "start_from_joints' report['joints']): the records' joints in that init's convention, measured on\n"
       "the first frame fitted from joints_pose= (default init_pose), as `kcgmm track --joint-convention\n"
       "init`; report['joints'] is the record's. later_joints= ({k: {name: xyz}}, the init's joints k frames\n"
       "after its first): the convention measured on those frames too, each component the median, as\n"
       "`kcgmm track --convention-frames`. convention_sides= 'pooled' (default) or 'own', as `kcgmm track\n"
       "--convention-sides`: a left and a right joint's offsets averaged as mirror images, or each its own.\n"
       "Frame summaries go to logging.getLogger('kcgmm') (debug).\n"
       "Keywords: every EmOptions, TrackOptions and FrameReadOptions field, the library's defaults:\n" +
       keyword_list(true))
          .c_str());

  // ---- The command line's start: from an init of joints, or the body found from the voxels, widths from the hull
  m.def(
      "start_from_joints",
      [](const Model& md, py::handle init, bool calibrate, bool check_sides) {
        PoseRecord record;
        std::string name = "init";
        if (py::isinstance<py::dict>(init)) {
          record = record_from_dict(init, name);
        } else {
          name = fspath(init);
          py::gil_scoped_release release;
          record = read_pose_file(name);
        }
        StartingPoint start = starting_point(md, record, name, calibrate, check_sides);
        py::list text, exchanged;
        for (const ExchangedSides& e : start.exchanged) {
          exchanged.append(
              py::dict("pair"_a = e.pair, "rms_given"_a = e.rms_given, "rms_exchanged"_a = e.rms_exchanged));
          text.append(describe(e, name));
        }
        py::object scale = py::none();
        if (start.calibration) {
          py::dict per_segment;
          for (int i = 0; i < start.model.num_segments(); ++i)
            per_segment[py::str(start.model.segments[i].name)] = start.calibration->scale[i];
          scale = per_segment;
          text.append(describe(start.model, *start.calibration));
        }
        py::dict joints;
        for (const auto& [joint, p] : start.joints) joints[py::str(joint)] = to_numpy(p);
        py::dict report("joints"_a = joints, "scale"_a = scale, "exchanged"_a = exchanged, "text"_a = text);
        return py::make_tuple(std::make_shared<Model>(std::move(start.model)), std::move(start.pose), report);
      },
      "model"_a, "init"_a, py::kw_only(), "calibrate"_a = true, "check_sides"_a = true,
      "The start `kcgmm track --init FILE` makes from an init file (a path) or record (a dict): returns\n"
      "(model, pose, report). With an init of joints only, the model's segment lengths are scaled to\n"
      "them (calibrate=False: kept), a pair of limbs labelled the other way round is renamed\n"
      "(check_sides=False: kept as given, --init-as-given; initialize.hpp) and the model is placed on\n"
      "them; an init with every segment is that pose. report: joints (the init's, renamed as used: give\n"
      "them to track(joints=) for the init's convention), scale ({segment: factor}, None when not\n"
      "calibrated), exchanged ([{pair, rms_given, rms_exchanged}]) and text (the command line's lines).");
  m.def(
      "width_defaults",
      [](const Model& md) {
        WidthCalibrationOptions widths;
        widths.segments = default_width_segments(md);
        Options with;
        with.track.em = with_width_defaults(with.track.em, widths);
        const Options plain;
        py::dict d;
        for (const Keyword& k : keywords())
          if (k.em && !k.get(with).equal(k.get(plain))) d[k.name] = k.get(with);
        return d;
      },
      "model"_a,
      "The EM keywords `kcgmm track` sets when it measures the model's widths on the hull (--calibrate-widths\n"
      "auto): {'outlier_weight': 0.02, 'parameter_tolerance': 0.05} for a body, {} for a model with no\n"
      "segments to widen (the hand). Pass them to auto_initialize, calibrate_widths and track to follow\n"
      "the command line (docs/python.md).");
  m.def(
      "auto_initialize",
      [](const Model& md, py::handle frames, bool scale, double subject_height, const py::kwargs& kwargs) {
        const Options options = options_from(kwargs, true, "auto_initialize");
        AutoInitOptions search;
        search.em = options.track.em;
        search.scale_lengths = scale;
        search.subject_height = subject_height;
        if (subject_height != 0 && !scale) throw OptionError("auto_initialize: subject_height needs scale=True");
        if (const std::string why = search.validate(); !why.empty()) throw OptionError("auto_initialize: " + why);
        std::unique_ptr<FrameSource> source = frame_source(frames, options.read);
        std::optional<AutoInit> found;
        {
          py::gil_scoped_release release;
          found = auto_initialize(md, *source, options.track.first_frame, search);
        }
        source.reset();
        const AutoInitReport& r = found->report;
        const auto hypothesis = [](const AutoInitHypothesis& h) {
          return py::dict("name"_a = h.name, "yaw_deg"_a = h.yaw_deg, "facing_deg"_a = h.facing_deg,
                          "score"_a = h.score, "objective_per_point"_a = h.objective_per_point,
                          "explained"_a = h.explained);
        };
        py::dict report("frame"_a = r.frame, "skipped_empty"_a = r.skipped_empty, "points"_a = r.points,
                        "hull_height"_a = r.hull_height, "model_height"_a = r.model_height, "scale"_a = r.scale,
                        "subject_height"_a = r.subject_height, "width_scale"_a = r.width_scale,
                        "hull_volume"_a = r.hull_volume, "body_volume"_a = r.body_volume, "hypotheses"_a = r.hypotheses,
                        "chosen"_a = hypothesis(r.chosen), "flipped"_a = hypothesis(r.flipped),
                        "motion_frames"_a = r.motion_frames, "candidates_tracked"_a = r.candidates_tracked,
                        "motion_objective_chosen"_a = r.motion_objective_chosen,
                        "motion_objective_flipped"_a = r.motion_objective_flipped, "seconds"_a = r.seconds,
                        "warnings"_a = r.warnings, "text"_a = describe(r));
        return py::make_tuple(std::make_shared<Model>(std::move(found->model)), std::move(found->pose), report);
      },
      "model"_a, "frames"_a, py::kw_only(), "scale"_a = true, "subject_height"_a = 0.0,
      ("The start of a body found from the voxels alone, as `kcgmm track` without --init does\n"
       "(docs/auto-init.md): returns (model, pose, report), the model scaled to the hull (scale=False:\n"
       "the model's own size; subject_height=H: lengths scaled to a known standing height H m instead of\n"
       "searched), the start pose of frame report['frame'] (the first non-empty one from\n"
       "first_frame on) and the search's report (report['text'] is the command line's stderr lines).\n"
       "frames as track()'s. Keywords: track()'s (the search's EM options, first_frame, reading).\n"
       "Raises InputError for a hull no body can be, OptionError for a model that is not a body.\n" +
       keyword_list(true))
          .c_str());
  m.def(
      "calibrate_widths",
      [](const Model& md, py::handle frames, const Pose& start, py::handle segments, std::size_t width_frames,
         const py::kwargs& kwargs) {
        const Options options = options_from(kwargs, true, "calibrate_widths");
        check_pose(md, start);
        WidthCalibrationOptions widths;
        widths.frames = width_frames;
        if (segments.is_none()) widths.segments = default_width_segments(md);
        else widths.segments = segments.cast<std::vector<std::string>>();
        if (const std::string why = widths.validate(md); !why.empty()) throw OptionError(why);
        std::unique_ptr<FrameSource> source = frame_source(frames, options.read);
        WidthCalibrationReport report;
        std::optional<Model> widened;
        {
          py::gil_scoped_release release;
          widened = calibrate_widths(md, *source, start, options.track, widths, &report);
        }
        source.reset();
        py::dict scales;
        for (int i = 0; i < md.num_segments(); ++i)
          if (i < static_cast<int>(report.scale.size()) && report.scale[i] != Vec3::Ones())
            scales[py::str(md.segments[i].name)] =
                py::make_tuple(report.scale[i].x(), report.scale[i].y(), report.scale[i].z());
        py::dict d("frames"_a = report.frames, "scale"_a = scales, "seconds"_a = report.seconds,
                   "text"_a = describe(*widened, report));
        const Pose first = report.first_fit.value_or(start);
        return py::make_tuple(std::make_shared<Model>(std::move(*widened)), first, d);
      },
      "model"_a, "frames"_a, "start_pose"_a, "segments"_a = py::none(), py::kw_only(), "width_frames"_a = 5,
      ("The model with segments widened to the hull's spread across their axis, measured on the first\n"
       "width_frames fitted frames tracked from start_pose, as `kcgmm track` does by default\n"
       "(--calibrate-widths; docs/auto-init.md step 5): returns (model, pose, report), the pose being the\n"
       "measuring run's fit of the first frame, where the widened run starts (start_pose when that frame\n"
       "is empty). segments: names, or None for the model's default (a body's torso, thighs and shins;\n"
       "none for other models). report: frames measured, the factors per widened segment (x, y, z),\n"
       "seconds, and report['text'], the command line's stderr line. Keywords: track()'s:\n" +
       keyword_list(true))
          .c_str());

  // ---- Pose records and files
  m.def(
      "make_record",
      [](const Model& md, const Pose& pose, long frame) {
        check_pose(md, pose);
        return record_to_dict(make_record(md, pose, frame));
      },
      "model"_a, "pose"_a, "frame"_a = 0, "The pose-file record (dict, schema kcgmm.pose/1) of a pose.");
  m.def(
      "pose_from_record",
      [](const Model& md, py::handle record) {
        return pose_from_record(md, record_from_dict(record, "record"), "record");
      },
      "model"_a, "record"_a, "The Pose of a record's segments (weights when present, else by volume).");
  m.def(
      "read_pose",
      [](py::handle path, std::shared_ptr<Model> md) {
        const std::string p = fspath(path);
        PoseRecord r;
        {
          py::gil_scoped_release release;
          r = read_pose_file(p);
        }
        if (!md) {
          if (r.model.empty()) throw InputError(p, "the record names no \"model\": pass model=");
          md = std::make_shared<Model>(resolve_model(r.model));
        }
        return pose_from_record(*md, r, p);
      },
      "path"_a, "model"_a = nullptr,
      "The Pose in a pose file (a JSON object, or the first line of a JSON-lines file). Without model=\n"
      "the model named in the record is loaded.");
  m.def(
      "read_poses",
      [](py::handle path) {
        const std::string p = fspath(path);
        std::vector<PoseRecord> records;
        {
          py::gil_scoped_release release;
          records = read_poses(p);
        }
        py::list out;
        for (const auto& r : records) out.append(record_to_dict(r));
        return out;
      },
      "path"_a, "Every record of a JSON-lines poses file, as dicts.");
  m.def(
      "write_poses",
      [](py::handle path, py::handle records, std::shared_ptr<Model> md) {
        std::string name;
        const std::vector<PoseRecord> rs = records_arg(records, md, "records", name);
        PoseWriter writer(fspath(path));
        py::gil_scoped_release release;
        for (const auto& r : rs) writer.write(r);
      },
      "path"_a, "records"_a, "model"_a = nullptr,
      "Writes a JSON-lines poses file: records are dicts, or Poses / (Pose, report) pairs when model= is\n"
      "given (frame = the report's 'frame', else the position in the list). Every record is validated\n"
      "before the file is opened.");

  m.def(
      "export_poses",
      [](py::handle poses, const std::string& to, py::handle out, std::shared_ptr<Model> md, double fps, double lowpass,
         int lowpass_order, const std::string& units, double sigma, const std::string& bone_names,
         const std::string& rest, const std::string& up) {
        ExportOptions o;
        o.frame_rate = fps;
        o.lowpass_hz = lowpass;
        o.lowpass_order = lowpass_order;
        if (units != "m" && units != "mm") throw OptionError("units: m or mm, not '" + units + "'");
        o.millimetres = units == "mm";
        o.ellipsoid_sigmas = sigma;
        o.bone_names = parse_bone_names(bone_names);
        o.rest = parse_rest_pose(rest);
        if (up != "y" && up != "z") throw OptionError("up: y or z, not '" + up + "'");
        o.y_up = up == "y";
        const ExportFormat format = parse_export_format(to);
        const std::string in = fspath(poses), path = fspath(out);
        ExportReport r;
        {
          py::gil_scoped_release release;
          r = md ? export_sequence(make_pose_sequence(*md, read_poses(in), in), format, path, o)
                 : export_poses(in, format, path, "", o);
        }
        py::dict d;
        d["out"] = r.out;
        d["format"] = std::string(to_string(r.format));
        d["model"] = r.model;
        d["frames"] = r.frames;
        d["frame_rate"] = r.frame_rate;
        d["gaps"] = r.gaps;
        return d;
      },
      "poses"_a, "to"_a, "out"_a, py::kw_only(), "model"_a = nullptr, "fps"_a = 0.0, "lowpass"_a = 0.0,
      "lowpass_order"_a = 4, "units"_a = "m", "sigma"_a = 2.0, "bone_names"_a = "kcgmm", "rest"_a = "auto",
      "up"_a = "y",
      "`kcgmm export`: a poses file as to='bvh', 'csv', 'gltf', 'trc', 'mot', 'c3d', 'angles-csv' or\n"
      "'poses' (the file again; with lowpass=HZ its joints and segments low-passed after tracking, zero-lag\n"
      "Butterworth, docs/export.md). fps= overrides the records' \"time\". Overwrites out. Returns\n"
      "{out, format, model, frames, frame_rate, gaps}.");

  // ---- Evaluation
  m.def(
      "evaluate",
      [](py::handle truth, py::handle estimate, py::object relative_to, double lost_threshold,
         std::optional<long> first_frame, std::optional<long> last_frame, long skip, std::shared_ptr<Model> md) {
        EvalOptions o;
        if (!relative_to.is_none()) o.relative_to = relative_to.cast<std::string>();
        o.lost_threshold = lost_threshold;
        o.first_frame = first_frame;
        o.last_frame = last_frame;
        o.skip = skip;
        throw_if_invalid(o.validate());
        const std::vector<PoseRecord> t = records_arg(truth, md, "truth", o.truth_name);
        const std::vector<PoseRecord> e = records_arg(estimate, md, "estimate", o.estimate_name);
        std::string json;
        {
          py::gil_scoped_release release;
          json = to_json(evaluate(t, e, o));
        }
        return json_module().attr("loads")(json);
      },
      "truth"_a, "estimate"_a, py::kw_only(), "relative_to"_a = py::none(), "lost_threshold"_a = 0.15,
      "first_frame"_a = py::none(), "last_frame"_a = py::none(), "skip"_a = 0, "model"_a = nullptr,
      "Joint, segment-centre and angle errors of estimate against truth, frames matched by number.\n"
      "Each side is a poses file path or a list of records (dicts; Poses or (Pose, report) with\n"
      "model=). Returns the report of `kcgmm eval --json` as a dict (metres, degrees).");
}
