// The Python module `pelt` (pybind11): scenes from a file or a dict, any key changed the way
// `pelt render --set` changes it, frames and their layers as NumPy float arrays, the sampling
// points as arrays, material units and low-pass BTFs read into arrays. The GIL is released while
// a scene is built, sampled or rendered. pelt's InputError and UsageError become pelt.InputError
// and pelt.UsageError (both ValueError), with pelt's message. docs: README.md, "Python".
#include <pelt/btf/btf.h>
#include <pelt/btf/hemisphere.h>
#include <pelt/btf/pbtf.h>
#include <pelt/core/error.h>
#include <pelt/core/image.h>
#include <pelt/core/memory.h>
#include <pelt/geometry/mesh.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/io/json_reader.h>
#include <pelt/material/material_unit.h>
#include <pelt/material/unit_storage.h>
#include <pelt/sampling/surface_points.h>
#include <pelt/sampling/tilt.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;
namespace fs = std::filesystem;

namespace pelt::python {
namespace {

using FloatArray = py::array_t<float, py::array::c_style>;

// An image as a (height, width, channels) float32 array (a copy: the frame is reused).
FloatArray to_array(const Image& img) {
  FloatArray a({py::ssize_t(img.height()), py::ssize_t(img.width()), py::ssize_t(img.channels())});
  if (!img.data().empty())
    std::memcpy(a.mutable_data(), img.data().data(), img.data().size() * sizeof(float));
  return a;
}

// Per-point vectors as an (n, N) float32 array.
template <class V>
FloatArray vectors_to_array(const std::vector<V>& v) {
  constexpr py::ssize_t n = V::length();
  FloatArray a({py::ssize_t(v.size()), n});
  float* out = a.mutable_data();
  for (size_t i = 0; i < v.size(); ++i)
    for (py::ssize_t c = 0; c < n; ++c) out[i * size_t(n) + size_t(c)] = v[i][int(c)];
  return a;
}

py::dict points_to_dict(const SurfacePoints& p) {
  py::dict d;
  d["position"] = vectors_to_array(p.position);
  d["normal"] = vectors_to_array(p.normal);
  d["face_normal"] = vectors_to_array(p.face_normal);
  d["tilt"] = vectors_to_array(p.tilt);
  d["bary"] = vectors_to_array(p.bary);
  if (p.has_uv) d["uv"] = vectors_to_array(p.uv);
  d["triangle"] = py::array_t<uint32_t>(py::ssize_t(p.triangle.size()), p.triangle.data());
  return d;
}

// Where the installed module finds share/pelt (beside its own prefix), else the build's checkout.
fs::path bundled_dir() {
  const py::module_ self = py::module_::import("pelt");
  const fs::path here = fs::path(self.attr("__file__").cast<std::string>()).parent_path();
  const fs::path installed = (here / PELT_PY_TO_SHARE).lexically_normal();
  std::error_code ec;
  if (fs::is_regular_file(installed / "examples/bunny_fur.json", ec)) return installed;
  return fs::path(PELT_PY_SOURCE_DIR);
}

// A scene description (its JSON text and where its relative paths start) with the --set
// assignments made so far; the built Scene and a renderer are made on first use and kept until
// the next change. One lock serialises the builds and renders of one PyScene across threads.
class PyScene {
 public:
  PyScene(std::string text, std::string file, fs::path base_dir)
      : text_(std::move(text)), file_(std::move(file)), base_dir_(std::move(base_dir)) {
    desc_ = parse_scene_text(text_, file_, base_dir_, sets_);  // validates now, with the file's name
  }

  // `key.path=value` exactly as --set takes it (the value is JSON text, or a bare string).
  void set_assignment(const std::string& assignment) {
    std::lock_guard lock(mutex_);
    std::vector<std::string> sets = sets_;
    sets.push_back(assignment);
    desc_ = parse_scene_text(text_, file_, base_dir_, sets);  // throws, leaving the scene as it was
    sets_ = std::move(sets);
    renderer_.reset();
    scene_.reset();
  }

  const std::vector<std::string>& assignments() const { return sets_; }
  const SceneDesc& desc() const { return desc_; }
  const std::string& file() const { return file_; }

  // The frame of the scene's camera at its resolution or (width, height). Call without the GIL.
  Frame render(int width, int height, Backend backend, bool all_layers) {
    std::lock_guard lock(mutex_);
    build();
    if (!renderer_ || renderer_backend_ != backend) {
      renderer_.reset();
      renderer_ = make_frame_renderer(backend, *scene_);
      renderer_backend_ = backend;
    }
    const Camera cam = width > 0 || height > 0 ? scene_->camera(width > 0 ? width : desc_.image.width,
                                                                height > 0 ? height : desc_.image.height)
                                               : scene_->camera();
    Frame f;
    f.want_depth = f.want_normal = f.want_point_id = all_layers;
    renderer_->render(cam, f);
    return f;
  }

  // The scene's points (sampled and tilted) without loading its unit or BTF. Without the GIL.
  SurfacePoints sample() {
    std::lock_guard lock(mutex_);
    if (scene_) return scene_->points();
    const Mesh mesh = load_mesh(desc_.mesh.path, MeshOptions{desc_.mesh.crease_deg});
    check_tilt_desc(mesh, desc_.tilt, desc_.mesh.path.string());
    SurfacePoints pts = sample_surface(mesh, desc_.sampling, file_);
    compute_tilts(mesh, desc_.tilt, pts);
    return pts;
  }

 private:
  void build() {
    if (!scene_) scene_ = std::make_unique<Scene>(desc_);
  }

  std::string text_, file_;
  fs::path base_dir_;
  std::vector<std::string> sets_;
  SceneDesc desc_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<FrameRenderer> renderer_;
  Backend renderer_backend_ = Backend::Cpu;
  std::mutex mutex_;
};

// A Python value as compact JSON text (Python's json module), as one would write it after --set.
std::string json_text(const py::object& value) {
  return py::module_::import("json")
      .attr("dumps")(value, py::arg("separators") = py::make_tuple(",", ":"))
      .cast<std::string>();
}

std::unique_ptr<PyScene> scene_from_file(const fs::path& path) {
  const std::string text = read_file(path);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return std::make_unique<PyScene>(text, path.string(), dir);
}

// A scene from a dict (JSON-encoded by Python's json module; relative paths from base_dir), a
// path, or nothing (the bundled default scene).
std::unique_ptr<PyScene> make_scene(const py::object& source, const std::optional<fs::path>& base_dir) {
  if (source.is_none()) return scene_from_file(bundled_dir() / "examples/bunny_fur.json");
  if (py::isinstance<py::dict>(source)) {
    const std::string text = json_text(source);
    return std::make_unique<PyScene>(text, "<dict>", base_dir ? *base_dir : fs::current_path());
  }
  if (base_dir) throw UsageError("base_dir is for a scene given as a dict, not a file");
  return scene_from_file(source.cast<fs::path>());
}

Backend backend_named(const std::string& name) {
  const auto b = kBackendNames.find(name);
  if (!b) throw UsageError("backend: unknown backend '" + name + "' (cpu or gl)");
  return *b;
}

// A frame rendered with the GIL released (other Python threads run meanwhile).
Frame render_released(PyScene& s, int width, int height, const std::string& backend,
                      bool all_layers = false) {
  if (width < 0 || width > 16384 || height < 0 || height > 16384)
    throw UsageError("render: width and height must be in [0, 16384] (0 = the scene's)");
  const Backend b = backend_named(backend);
  py::gil_scoped_release release;
  return s.render(width, height, b, all_layers);
}

py::dict frame_to_dict(const Frame& f) {
  py::dict d;
  d["final"] = to_array(f.final);
  d["btf"] = to_array(f.surface);
  if (!f.pattern.empty()) d["pattern"] = to_array(f.pattern);
  if (!f.depth.empty()) d["depth"] = to_array(f.depth);
  if (!f.normal.empty()) d["normal"] = to_array(f.normal);
  if (!f.point_id.empty()) d["point_id"] = to_array(f.point_id);
  d["micropolygons"] = f.micropolygons;
  py::dict t;
  t["surface_ms"] = f.timings.surface_ms, t["build_ms"] = f.timings.build_ms;
  t["pattern_ms"] = f.timings.pattern_ms, t["composite_ms"] = f.timings.composite_ms;
  t["total_ms"] = f.timings.total_ms;
  d["timings"] = t;
  return d;
}

py::dict unit_to_dict(const MaterialUnit& u) {
  py::dict d;
  d["name"] = u.name;
  d["description"] = u.description;
  d["kind"] = std::string(unit_kind_name(u.kind));
  py::list views;
  for (const UnitView& v : u.views) {
    py::dict vd;
    vd["theta_deg"] = double(v.theta) * 180.0 / kPi;
    vd["phi_deg"] = double(v.phi) * 180.0 / kPi;
    vd["image"] = to_array(v.image);
    vd["root"] = py::make_tuple(v.root.x, v.root.y);
    vd["aspect"] = v.aspect;
    vd["file"] = v.file;
    views.append(vd);
  }
  d["views"] = views;
  return d;
}

py::list directions_to_list(const std::vector<HemiDirection>& dirs) {
  py::list l;
  for (const HemiDirection& h : dirs) l.append(py::make_tuple(h.theta_deg, h.phi_deg));
  return l;
}

// The BTF's samples as a (k, k, views, lights, 3) array: [j, i, view, light, rgb], texel (i, j).
FloatArray btf_array(const LowPassBtf& b) {
  FloatArray a({py::ssize_t(b.k()), py::ssize_t(b.k()), py::ssize_t(b.view_count()),
                py::ssize_t(b.light_count()), py::ssize_t(3)});
  std::memcpy(a.mutable_data(), b.data().data(), b.data().size() * sizeof(float));
  return a;
}

// A (height, width[, channels]) float array (1 to 4 channels) as an Image.
Image from_array(const py::array_t<float, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2 && a.ndim() != 3)
    throw UsageError("write_image: expected a (height, width[, channels]) array");
  const py::ssize_t c = a.ndim() == 3 ? a.shape(2) : 1;
  if (c < 1 || c > 4) throw UsageError("write_image: expected 1 to 4 channels, got " + std::to_string(c));
  if (a.shape(0) < 1 || a.shape(1) < 1 || a.shape(0) > 65536 || a.shape(1) > 65536)
    throw UsageError("write_image: the image must be 1 to 65536 pixels on each side");
  Image img(int(a.shape(1)), int(a.shape(0)), int(c));
  std::memcpy(img.data().data(), a.data(), img.data().size() * sizeof(float));
  return img;
}

void bind_scene(py::module_& m) {
  py::class_<PyScene>(m, "Scene", "A pelt scene: a scene file or dict, with --set-style changes")
      .def(py::init(&make_scene), py::arg("source") = py::none(), py::arg("base_dir") = py::none(),
           "Scene(path) reads a scene file; Scene(dict, base_dir=None) a dict in the scene file's "
           "format (relative paths from base_dir, default the working folder); Scene() the bundled "
           "default scene.")
      .def(
          "set",
          [](PyScene& s, const std::string& key, const py::object& value) {
            const std::string text = json_text(value);
            s.set_assignment(key + "=" + text);
          },
          py::arg("key"), py::arg("value"),
          "Changes a key as `--set key=value` does; value is any JSON-encodable Python value.")
      .def("set_text", &PyScene::set_assignment, py::arg("assignment"),
           "Applies one `key.path=value` assignment, exactly as `pelt render --set` reads it.")
      .def_property_readonly("assignments", &PyScene::assignments, "The assignments made so far")
      .def_property_readonly("file", &PyScene::file, "The scene file (or <dict>), for messages")
      .def_property_readonly("width", [](const PyScene& s) { return s.desc().image.width; })
      .def_property_readonly("height", [](const PyScene& s) { return s.desc().image.height; })
      .def_property_readonly("mesh_path", [](const PyScene& s) { return s.desc().mesh.path; })
      .def_property_readonly("sampling_count", [](const PyScene& s) { return s.desc().sampling.count; })
      .def(
          "render_layers",
          [](PyScene& s, int width, int height, const std::string& backend) {
            return frame_to_dict(render_released(s, width, height, backend, true));
          },
          py::arg("width") = 0, py::arg("height") = 0, py::arg("backend") = "cpu",
          "Renders a frame: a dict of float32 (height, width, channels) arrays, 'final' (RGBA), "
          "'btf' (the surface layer, RGBA) and 'pattern' (without a unit: absent), and on the CPU "
          "backend 'depth' (distance along the view), 'normal' (world) and 'point_id' (the drawn "
          "point's index, -1 where none; without a unit: absent), with 'micropolygons' and 'timings'.")
      .def(
          "render",
          [](PyScene& s, int width, int height, const std::string& backend) {
            return to_array(render_released(s, width, height, backend).final);
          },
          py::arg("width") = 0, py::arg("height") = 0, py::arg("backend") = "cpu",
          "Renders the final image: a float32 (height, width, 4) linear RGBA array.")
      .def(
          "points",
          [](PyScene& s) {
            SurfacePoints p;
            {
              py::gil_scoped_release release;
              p = s.sample();
            }
            return points_to_dict(p);
          },
          "Samples and tilts the scene's points: a dict of arrays (position, normal, face_normal, "
          "tilt, bary: (n, 3); uv: (n, 2) when the mesh has them; triangle: (n,)).");
}

void bind_data(py::module_& m) {
  m.def(
      "load_unit", [](const fs::path& dir) { return unit_to_dict(load_unit(dir)); }, py::arg("folder"),
      "Reads a material unit folder: name, description, kind and its views (theta_deg, phi_deg, "
      "image: (h, w, 2) gray + alpha, root, aspect, file).");
  py::class_<LowPassBtf>(m, "Btf", "A low-pass-filtered BTF (.pbtf)")
      .def_property_readonly("k", &LowPassBtf::k, "Texels per side")
      .def_property_readonly("views", [](const LowPassBtf& b) { return directions_to_list(b.views()); })
      .def_property_readonly("lights", [](const LowPassBtf& b) { return directions_to_list(b.lights()); })
      .def_property_readonly("data", &btf_array, "(k, k, views, lights, 3) float32: [j, i, view, light]")
      .def(
          "eval",
          [](const LowPassBtf& b, std::pair<float, float> view, std::pair<float, float> light,
             std::pair<float, float> uv) {
            const Vec3 rgb = b.eval(Vec2(uv.first, uv.second), direction_from_angles(view.first, view.second),
                                    direction_from_angles(light.first, light.second));
            return py::make_tuple(rgb.x, rgb.y, rgb.z);
          },
          py::arg("view"), py::arg("light"), py::arg("uv") = std::pair<float, float>(0.5f, 0.5f),
          "Interpolated linear RGB for view and light (theta, phi) in degrees, as `pelt btf eval`.");
  m.def(
      "write_image",
      [](const fs::path& path, const py::array_t<float, py::array::c_style | py::array::forcecast>& a) {
        const Image img = from_array(a);
        py::gil_scoped_release release;
        write_image(path, img);
      },
      py::arg("path"), py::arg("image"),
      "Writes a linear float image (.png: sRGB 8-bit, .exr: float) through pelt's atomic writer.");
  m.def(
      "load_btf", [](const fs::path& path) { return read_pbtf(path); }, py::arg("path"),
      "Reads a .pbtf file.");
}

}  // namespace
}  // namespace pelt::python

PYBIND11_MODULE(pelt, m) {
  using namespace pelt::python;
  m.doc() = "pelt: micropolygon + low-pass BTF rendering of fur, carpet and towel";
  m.attr("__version__") = PELT_VERSION;
  py::register_exception<pelt::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<pelt::UsageError>(m, "UsageError", PyExc_ValueError);
  // Work that would not fit under pelt's memory limit is refused before allocating.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pelt::MemoryLimitError& e) {
      PyErr_SetString(PyExc_MemoryError, e.what());
    }
  });
  m.def(
      "data_dir", [] { return bundled_dir() / "data"; }, "The bundled data folder (meshes, units, BTFs).");
  m.def(
      "default_scene", [] { return bundled_dir() / "examples/bunny_fur.json"; },
      "The bundled default scene (what `pelt render` renders with no scene).");
  bind_scene(m);
  bind_data(m);
}
