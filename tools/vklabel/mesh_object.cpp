#include "tools/vklabel/mesh_object.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/align/pick.h"
#include "core/mesh/geometry.h"
#include "core/mesh/object_library.h"
#include "core/types/error.h"
#include "tools/vklabel/scene_library.h"

namespace vklabel::cli {
namespace {

namespace fs = std::filesystem;

Eigen::AlignedBox3d parseBox(const std::string& text) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  double v[6];
  for (double& x : v) in >> x;
  std::string rest;
  VKL_CHECK(in && !(in >> rest) && std::all_of(v, v + 6, [](double x) { return std::isfinite(x); }))
      << "--box: '" << text << "' is not six numbers x0,y0,z0,x1,y1,z1 (table frame, metres)";
  const Eigen::Vector3d a(v[0], v[1], v[2]), b(v[3], v[4], v[5]);
  VKL_CHECK((a.array() < b.array()).all())
      << "--box: '" << text << "': each minimum (x0,y0,z0) must be below its maximum (x1,y1,z1)";
  return Eigen::AlignedBox3d(a, b);
}

// --library: a .yaml/.yml file, else a folder that holds (or will hold) object_data.yaml.
std::string libraryFileFor(const MeshObjectOptions& o, const scene::Scene& scene) {
  if (o.library.empty()) {
    VKL_CHECK(!scene.files.library.empty())
        << scene.folder << "/scene.yaml: no object library to add '" << o.object << "' to; pass --library LIB "
        << "(a folder or .yaml file, created if missing) or set one with 'vklabel library use " << scene.folder
        << " LIB'";
    return scene::libraryPath(scene);
  }
  const std::string ext = fs::path(o.library).extension().string();
  return ext == ".yaml" || ext == ".yml" ? o.library : (fs::path(o.library) / "object_data.yaml").string();
}

}  // namespace

void addMeshObjectOptions(CLI::App& app, std::shared_ptr<MeshObjectOptions> o) {
  CLI::Option* object = app.add_option(
      "--object", o->object,
      "Cut the object at --click or in --box out of the scene mesh (above the table of 'vklabel align SCENE table') and "
      "add it to the library under this name");
  CLI::Option* click = app.add_option("--click", o->click, "A point on the object, x,y,z (world, metres)");
  app.add_option("--radius", o->radius_m, "Keep the surface within this distance of the click, measured along the table")
      ->check(CLI::PositiveNumber)
      ->capture_default_str()
      ->needs(click);
  CLI::Option* box = app.add_option("--box", o->box, "Keep the surface in this box x0,y0,z0,x1,y1,z1 (table frame, metres)");
  click->excludes(box)->needs(object);
  box->needs(object);
  const auto with_object = [&](CLI::Option* opt) { opt->needs(object); };
  with_object(app.add_option("--library", o->library,
                             "Library to add the object to: a folder (object_data.yaml inside) or a .yaml file, "
                             "created if missing; default: the scene's. A scene with no library records this one"));
  with_object(app.add_option("--triangles", o->triangles, "Simplify the object to about this many triangles (0: keep all)")
                  ->capture_default_str());
  with_object(app.add_option("--simplify-error", o->max_error_m, "Largest surface change simplification may make (m)")
                  ->check(CLI::NonNegativeNumber)
                  ->capture_default_str());
  with_object(app.add_option("--table-clearance", o->table_clearance_m,
                             "Surface lower than this above the table is table; the walls are extended down from "
                             "here and the bottom closed (m)")
                  ->check(CLI::NonNegativeNumber)
                  ->capture_default_str());
  with_object(app.add_option("--object-format", o->format, "Mesh file written into the library: ply (vertex colours) or obj")
                  ->check(CLI::IsMember({"ply", "obj"}))
                  ->capture_default_str());
  with_object(app.add_option("--object-label", o->label, "Label 1..65535; default: one above the largest in the library")
                  ->check(CLI::Range(1, 65535)));
  with_object(app.add_option("--class-name", o->class_name, "Human-readable class name; default: the object name"));
}

int runMeshObject(const MeshObjectOptions& o, const scene::Scene& scene, const Mesh& scene_mesh) {
  VKL_CHECK(!o.object.empty()) << "--object: give the name of the object to cut out";
  VKL_CHECK(o.click.empty() != o.box.empty())
      << "--object " << o.object << ": give where it is, either --click x,y,z (a point on it, world) or --box "
      << "x0,y0,z0,x1,y1,z1 (table frame)";
  VKL_CHECK(scene.T_world_table)
      << scene.folder << "/scene.yaml: no table frame (T_world_table), which --object needs to remove the table; "
      << "run 'vklabel align " << scene.folder << " table --frame N --pixel u,v' (a table pixel of log frame N) "
      << "or '... table --click x,y,z' (a point on the table) first";
  mesh::CutoutCrop crop;
  if (!o.click.empty()) crop.click_world = align::parsePoint(o.click, "--click");
  if (!o.box.empty()) crop.box_table = parseBox(o.box);
  crop.radius_m = o.radius_m;
  mesh::CutoutOptions options;
  options.table_clearance_m = o.table_clearance_m;
  if (o.triangles > 0) options.simplify = mesh::SimplifyOptions{.target_triangles = o.triangles, .max_error_m = o.max_error_m};
  else options.simplify.reset();
  const std::string library = libraryFileFor(o, scene);  // before the work: a missing library fails fast

  const mesh::ObjectCutout cut = mesh::cutOutObject(scene_mesh, *scene.T_world_table, crop, options);
  for (const std::string& w : cut.warnings) std::fprintf(stderr, "vklabel mesh: warning: %s\n", w.c_str());
  ObjectClass entry;
  entry.name = o.object;
  entry.label = o.label.value_or(0);
  entry.class_name = o.class_name;
  std::vector<std::string> warnings;
  const mesh::AddedObject added = mesh::addMeshToLibrary(library, entry, cut.mesh, o.format, &warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "vklabel mesh: warning: %s\n", w.c_str());

  const Eigen::Vector3f e = mesh::bounds(cut.mesh).extent();
  const Eigen::Vector3d t = cut.T_world_object.translation();
  std::printf("object %s: %zu triangles (%zu before simplification, error %.2g m), %.3f x %.3f x %.3f m; "
              "%zu other parts (%zu triangles) dropped, %zu bottom loops closed\n",
              o.object.c_str(), cut.mesh.triangles.size(), cut.triangles_before_simplify, cut.simplify_error_m, e.x(),
              e.y(), e.z(), cut.dropped_parts, cut.dropped_triangles, cut.bottom_loops);
  std::printf("object frame: bottom centre at %.4f,%.4f,%.4f (world), z along the table normal\n", t.x(), t.y(), t.z());
  std::printf("added %s (label %d) to %s: %s\n", o.object.c_str(), added.object.label, library.c_str(),
              added.object.mesh_path.c_str());
  if (scene.files.library.empty()) {
    useLibrary(scene.folder, library);
  } else if (fs::absolute(library).lexically_normal() != fs::absolute(scene::libraryPath(scene)).lexically_normal()) {
    std::printf("scene %s keeps its library %s ('vklabel library use %s %s' to switch)\n", scene.folder.c_str(),
                scene::libraryPath(scene).c_str(), scene.folder.c_str(), library.c_str());
  }
  return 0;
}

}  // namespace vklabel::cli
