// vklabel._core: the device, scenes as the label job loads them, and the label rasteriser
// rendering into caller-given (or library-made) arrays.
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <optional>

#include "core/mesh/object_library.h"
#include "core/render/label_job.h"
#include "core/render/label_renderer.h"
#include "core/util/thread_pool.h"
#include "python/src/bindings.h"
#include "python/src/buffers.h"

namespace vklabel::python {

namespace {

using render::LabelMode;
using render::LabelRenderer;

py::dict intrinsicsDict(const Intrinsics& K) {
  py::dict d;
  d["width"] = K.width, d["height"] = K.height, d["fx"] = K.fx, d["fy"] = K.fy, d["cx"] = K.cx, d["cy"] = K.cy;
  return d;
}

OwnedArray matrixArray(const Eigen::Isometry3d& T) {
  OwnedArray a = posesArray({T});
  a.shape = {4, 4};
  return a;
}

py::dict objectDict(const ObjectInstance& o) {
  py::dict d;
  d["name"] = o.object, d["class_id"] = o.class_id, d["instance_id"] = o.instance_id;
  d["T_world_object"] = matrixArray(o.T_world_object);
  d["mesh_path"] = o.mesh_path;
  return d;
}

// A scene folder loaded by the label job's loader (scene.yaml, log, camera, trajectory, objects,
// library, meshes), with the same checks and errors as `vklabel render`.
struct SceneHandle {
  std::string folder;
  render::LabelScene loaded;
};

std::shared_ptr<SceneHandle> loadScene(const std::string& folder, py::object warning) {
  render::LabelJobOptions options;
  options.scene = folder;
  std::vector<std::string> warnings;
  render::LabelJobObserver observer;
  observer.warning = [&](const std::string& w) { warnings.push_back(w); };
  auto s = std::make_shared<SceneHandle>();
  {
    py::gil_scoped_release release;
    s->loaded = render::loadLabelScene(options, observer);
  }
  s->folder = folder;
  for (const auto& w : warnings)
    if (!warning.is_none()) warning(w);
  return s;
}

py::dict readFrame(SceneHandle& s, long index) {
  io::FrameSource& log = *s.loaded.log;
  if (index < 0 || size_t(index) >= log.size())
    throw py::index_error("frame " + std::to_string(index) + " is outside " + log.path() + "'s " +
                          std::to_string(log.size()) + " frames");
  Frame f;
  {
    py::gil_scoped_release release;
    f = log.read(size_t(index));
  }
  OwnedArray depth = OwnedArray::make<float>({f.depth.height, f.depth.width});
  std::copy(f.depth.data.begin(), f.depth.data.end(), depth.data<float>());
  py::dict d;
  d["index"] = index, d["timestamp"] = log.timestamp(size_t(index));
  d["depth"] = std::move(depth);
  if (!f.color.empty()) {
    OwnedArray rgb = OwnedArray::make<uint8_t>({f.color.height, f.color.width, 3});
    std::copy(f.color.data.begin(), f.color.data.end(), rgb.data<uint8_t>());
    d["rgb"] = std::move(rgb);
  }
  const int k = s.loaded.pose_of_frame[size_t(index)];
  d["T_world_camera"] = k < 0 ? py::object(py::none())
                              : py::cast(matrixArray(s.loaded.scene.trajectory.poses[size_t(k)].T_world_camera));
  return d;
}

uint16_t id16(long v, const std::string& what) {
  if (v < 0 || v > 65535) throw py::value_error(what + " " + std::to_string(v) + " is outside 0..65535");
  return uint16_t(v);
}

// The label rasteriser, made once and called for many frames. Outputs go straight from the
// renderer's readback memory into the given arrays, one pool job per frame, without the GIL.
class Renderer {
 public:
  Renderer(const gpu::Context& ctx, const Intrinsics& K, const std::string& mode, uint32_t batch, uint32_t in_flight,
           float visibility_delta_m, const std::string& raster, bool cull_closed_meshes, unsigned threads)
      : unpack_(threads) {
    if (mode != "labels" && mode != "full")
      throw py::value_error("mode '" + mode + "': expected 'labels' (ids + depth) or 'full' (also masks, BOP stats)");
    if (raster != "auto" && raster != "graphics" && raster != "compute")
      throw py::value_error("raster '" + raster + "': expected 'auto', 'graphics' or 'compute'");
    if (K.width <= 0 || K.height <= 0 || K.fx <= 0 || K.fy <= 0)
      throw py::value_error("intrinsics: width, height, fx and fy must be positive");
    if (batch < 1) throw py::value_error("batch must be at least 1");
    render::LabelRendererConfig config{.intrinsics = K,
                                       .visibility_delta_m = visibility_delta_m,
                                       .batch = batch,
                                       .in_flight = std::max(1u, in_flight),
                                       .mode = mode == "full" ? LabelMode::Full : LabelMode::LabelsDepth,
                                       .raster = raster == "graphics"  ? render::LabelRaster::Graphics
                                                 : raster == "compute" ? render::LabelRaster::Compute
                                                                       : render::LabelRaster::Auto,
                                       .cull_closed_meshes = cull_closed_meshes};
    renderer_ = std::make_unique<LabelRenderer>(ctx, config);
  }

  // The loader's warnings (e.g. a mesh that does not look like metres) become Python warnings.
  uint32_t addMesh(const std::string& path, std::optional<double> scale) {
    std::vector<std::string> warnings;
    uint32_t id = 0;
    {
      py::gil_scoped_release release;
      const Mesh m = mesh::loadObjectMesh(ObjectClass{.name = path, .mesh_path = path, .scale = scale}, &warnings);
      id = renderer_->addMesh(m);
    }
    ++meshes_;
    for (const auto& w : warnings)
      if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) < 0) throw py::error_already_set();
    return id;
  }

  // Every object of the scene with its mesh (each mesh uploaded once) and ids, in the scene's order.
  void addSceneObjects(const SceneHandle& s) {
    const auto& S = s.loaded.scene;
    std::map<const Mesh*, uint32_t> ids;
    std::vector<render::RenderItem> items;
    for (size_t k = 0; k < S.objects.size(); ++k) {
      const Mesh* m = s.loaded.meshes[k].get();
      if (!ids.count(m)) ids[m] = renderer_->addMesh(*m), ++meshes_;
      items.push_back({ids[m], S.objects[k].T_world_object, uint16_t(S.objects[k].class_id),
                       uint16_t(S.objects[k].instance_id)});
    }
    items_ = std::move(items);
  }

  void setObjects(const std::vector<py::tuple>& objects) {
    std::vector<render::RenderItem> items;
    for (size_t k = 0; k < objects.size(); ++k) {
      const std::string what = "objects[" + std::to_string(k) + "]";
      if (objects[k].size() != 4) throw py::value_error(what + ": expected (mesh, T_world_object, class_id, instance_id)");
      const long mesh = objects[k][0].cast<long>();
      if (mesh < 0 || mesh >= long(meshes())) throw py::value_error(what + ": mesh " + std::to_string(mesh) + " was not added (add_mesh)");
      items.push_back({uint32_t(mesh), poseFrom(objects[k][1].cast<py::buffer>(), what + ".T_world_object"),
                       id16(objects[k][2].cast<long>(), what + ": class_id"),
                       id16(objects[k][3].cast<long>(), what + ": instance_id")});
    }
    items_ = std::move(items);
  }

  size_t meshes() const { return meshes_; }
  size_t objects() const { return items_.size(); }
  bool full() const { return renderer_->config().mode == LabelMode::Full; }
  const Intrinsics& intrinsics() const { return renderer_->config().intrinsics; }

  py::object render(py::buffer poses_buffer, std::optional<py::buffer> class_ids, std::optional<py::buffer> instance_ids,
                    std::optional<py::buffer> depth, std::optional<py::buffer> sensor_depth,
                    std::optional<py::buffer> masks, std::optional<py::buffer> masks_visib) {
    const std::vector<Eigen::Isometry3d> poses = posesFrom(std::move(poses_buffer), "T_world_camera");
    const size_t n = poses.size(), pixels = size_t(intrinsics().width) * size_t(intrinsics().height);
    const size_t K = items_.size();
    py::buffer_info keep[6];
    uint16_t* out_class = class_ids ? checked<uint16_t>(*class_ids, "class_ids", n * pixels, true, &keep[0]) : nullptr;
    uint16_t* out_instance =
        instance_ids ? checked<uint16_t>(*instance_ids, "instance_ids", n * pixels, true, &keep[1]) : nullptr;
    float* out_depth = depth ? checked<float>(*depth, "depth", n * pixels, true, &keep[2]) : nullptr;
    if (!full() && (sensor_depth || masks || masks_visib))
      throw py::value_error("sensor_depth, masks and masks_visib need a renderer made with mode='full'");
    std::vector<const ImageF32*> sensor;
    std::vector<ImageF32> sensor_images;
    if (sensor_depth) {
      const float* d = checked<float>(*sensor_depth, "sensor_depth", n * pixels, false, &keep[3]);
      sensor_images.resize(n);
      for (size_t i = 0; i < n; ++i) {
        sensor_images[i] = ImageF32(intrinsics().width, intrinsics().height);
        std::copy(d + i * pixels, d + (i + 1) * pixels, sensor_images[i].data.begin());
        sensor.push_back(&sensor_images[i]);
      }
    }
    uint8_t* out_masks = masks ? checked<uint8_t>(*masks, "masks", n * K * pixels, true, &keep[4]) : nullptr;
    uint8_t* out_visib =
        masks_visib ? checked<uint8_t>(*masks_visib, "masks_visib", n * K * pixels, true, &keep[5]) : nullptr;
    std::vector<std::vector<ObjectLabel>> stats(full() ? n : 0);
    {
      py::gil_scoped_release release;
      const bool with_masks = out_masks || out_visib;
      renderer_->renderStream(poses, items_, sensor, with_masks, [&](std::shared_ptr<const render::LabelBatch> b) {
        for (uint32_t f = 0; f < b->size(); ++f)
          unpack_.submit([&, b, f] {
            const size_t i = b->first() + f;
            if (!full()) return unpackView(b->view(f), i * pixels, out_class, out_instance, out_depth);
            LabelFrame L = b->frame(f);
            for (size_t p = 0; p < pixels; ++p) {
              if (out_class) out_class[i * pixels + p] = L.class_ids.data[p];
              if (out_instance) out_instance[i * pixels + p] = L.instance_ids.data[p];
              if (out_depth) out_depth[i * pixels + p] = L.depth.data[p];
            }
            for (size_t k = 0; k < L.objects.size() && with_masks; ++k) {
              const size_t at = (i * K + k) * pixels;
              if (out_masks) std::copy(L.objects[k].mask.data.begin(), L.objects[k].mask.data.end(), out_masks + at);
              if (out_visib)
                std::copy(L.objects[k].mask_visib.data.begin(), L.objects[k].mask_visib.data.end(), out_visib + at);
              L.objects[k].mask = {}, L.objects[k].mask_visib = {};
            }
            stats[i] = std::move(L.objects);
          });
      });
      unpack_.wait();
    }
    if (!full()) return py::none();
    py::list frames;
    for (const auto& objects : stats) {
      py::list list;
      for (const ObjectLabel& o : objects) list.append(objectLabelDict(o));
      frames.append(list);
    }
    return frames;
  }

  double lastGpuMs() const { return renderer_->lastGpuMs(); }

 private:
  static void unpackView(const render::LabelView& v, size_t at, uint16_t* cls, uint16_t* inst, float* depth) {
    const size_t pixels = size_t(v.width) * size_t(v.height);
    for (size_t p = 0; p < pixels; ++p) {
      const uint32_t id = v.id(p);
      if (cls) cls[at + p] = render::LabelView::classId(id);
      if (inst) inst[at + p] = render::LabelView::instanceId(id);
      if (depth) depth[at + p] = v.depth(p);
    }
  }

  static py::dict objectLabelDict(const ObjectLabel& o) {
    py::dict d;
    d["class_id"] = o.class_id, d["instance_id"] = o.instance_id;
    d["T_camera_object"] = matrixArray(o.T_camera_object);
    d["px_count_all"] = o.px_count_all, d["px_count_image"] = o.px_count_image;
    d["px_count_valid"] = o.px_count_valid, d["px_count_visib"] = o.px_count_visib;
    d["visib_fract"] = o.visib_fract;
    d["bbox_obj"] = py::tuple(py::cast(o.bbox_obj)), d["bbox_visib"] = py::tuple(py::cast(o.bbox_visib));
    return d;
  }

  std::unique_ptr<LabelRenderer> renderer_;
  std::vector<render::RenderItem> items_;
  size_t meshes_ = 0;
  util::ThreadPool unpack_;  // after the renderer: no unpack job outlives its batch
};

}  // namespace

void bindRender(py::module_& m) {
  py::class_<gpu::Context>(m, "Device", "A Vulkan device (the first discrete GPU, else integrated, else lavapipe).")
      .def(py::init([](const std::string& name, bool validation) {
             py::gil_scoped_release release;
             return std::make_unique<gpu::Context>(gpu::ContextOptions{.device = name, .validation = validation});
           }),
           py::arg("name") = "", py::arg("validation") = false,
           "name: index or name substring ('llvmpipe', 'H100'); empty: $VKLABEL_DEVICE, else the default choice")
      .def_property_readonly("name", [](const gpu::Context& c) { return c.info().name; })
      .def_property_readonly("driver", [](const gpu::Context& c) { return c.info().driver; });

  py::class_<SceneHandle, std::shared_ptr<SceneHandle>>(m, "SceneData", "A scene folder as `vklabel render` loads it.")
      .def_readonly("folder", &SceneHandle::folder)
      .def_property_readonly("intrinsics", [](const SceneHandle& s) { return intrinsicsDict(s.loaded.scene.intrinsics); })
      .def_property_readonly("T_world_camera", [](const SceneHandle& s) {
        std::vector<Eigen::Isometry3d> poses;
        for (const auto& p : s.loaded.scene.trajectory.poses) poses.push_back(p.T_world_camera);
        return posesArray(poses);
      })
      .def_property_readonly("frames", [](const SceneHandle& s) {
        std::vector<int> frames;
        for (size_t i = 0; i < s.loaded.pose_of_frame.size(); ++i)
          if (s.loaded.pose_of_frame[i] >= 0) frames.push_back(int(i));
        return frames;
      })
      .def_property_readonly("timestamps", [](const SceneHandle& s) {
        std::vector<double> t;
        for (const auto& p : s.loaded.scene.trajectory.poses) t.push_back(p.timestamp);
        return t;
      })
      .def_property_readonly("objects", [](const SceneHandle& s) {
        py::list l;
        for (const auto& o : s.loaded.scene.objects) l.append(objectDict(o));
        return l;
      })
      .def_property_readonly("log_path", [](const SceneHandle& s) { return s.loaded.log->path(); })
      .def_property_readonly("log_frames", [](const SceneHandle& s) { return s.loaded.log->size(); })
      .def("read_frame", &readFrame, py::arg("index"));
  m.def("load_scene", &loadScene, py::arg("folder"), py::arg("warning") = py::none());

  py::class_<Renderer>(m, "Renderer")
      .def(py::init([](const gpu::Context& ctx, py::dict K, const std::string& mode, uint32_t batch,
                       uint32_t in_flight, float delta, const std::string& raster, bool cull, unsigned threads) {
             Intrinsics k{.width = K["width"].cast<int>(), .height = K["height"].cast<int>(),
                          .fx = K["fx"].cast<double>(), .fy = K["fy"].cast<double>(),
                          .cx = K["cx"].cast<double>(), .cy = K["cy"].cast<double>()};
             py::gil_scoped_release release;
             return std::make_unique<Renderer>(ctx, k, mode, batch, in_flight, delta, raster, cull, threads);
           }),
           py::arg("device"), py::arg("intrinsics"), py::arg("mode") = "labels", py::arg("batch") = 64,
           py::arg("in_flight") = 3, py::arg("visibility_delta_m") = 0.015f, py::arg("raster") = "auto",
           py::arg("cull_closed_meshes") = true, py::arg("threads") = 0, py::keep_alive<1, 2>())
      .def("add_mesh", &Renderer::addMesh, py::arg("path"), py::arg("scale") = py::none())
      .def("add_scene_objects", &Renderer::addSceneObjects, py::arg("scene"))
      .def("set_objects", &Renderer::setObjects, py::arg("objects"))
      .def_property_readonly("objects", &Renderer::objects)
      .def_property_readonly("full", &Renderer::full)
      .def_property_readonly("intrinsics", [](const Renderer& r) { return intrinsicsDict(r.intrinsics()); })
      .def_property_readonly("last_gpu_ms", &Renderer::lastGpuMs)
      .def("render", &Renderer::render, py::arg("T_world_camera"), py::arg("class_ids") = py::none(),
           py::arg("instance_ids") = py::none(), py::arg("depth") = py::none(), py::arg("sensor_depth") = py::none(),
           py::arg("masks") = py::none(), py::arg("masks_visib") = py::none());
}

}  // namespace vklabel::python
