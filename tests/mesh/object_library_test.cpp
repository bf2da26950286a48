// The object library file (LabelFusion object_data.yaml + our fields), folders of meshes and the
// YCB-Video numbering, and the mesh cache.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/mesh/object_library.h"
#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using mesh::ObjectLibrary;

const char* kTriangleObj = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";

// A folder with meshes/a.obj, meshes/b.obj and an absolute-path mesh elsewhere.
fs::path libraryFolder(const std::string& name) {
  const fs::path dir = test::freshOutputDir(name);
  fs::create_directories(dir / "lib" / "meshes");
  test::writeFile(dir / "lib" / "meshes" / "a.obj", kTriangleObj);
  test::writeFile(dir / "lib" / "meshes" / "b.obj", kTriangleObj);
  test::writeFile(dir / "elsewhere.obj", kTriangleObj);
  return dir;
}

std::string loadError(const fs::path& dir, const std::string& yaml) {
  test::writeFile(dir / "lib" / "object_data.yaml", yaml);
  try {
    ObjectLibrary::load((dir / "lib" / "object_data.yaml").string());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ObjectLibrary, LabelFusionFileRoundTrip) {
  const fs::path dir = libraryFolder("mesh_library_roundtrip");
  const std::string abs = (dir / "elsewhere.obj").string();
  // LabelFusion's own layout: mesh + label only, plus our optional fields on some objects.
  test::writeFile(dir / "lib" / "object_data.yaml",
                  "drill:\n  mesh: meshes/a.obj\n  label: 1\n"
                  "mug:\n  mesh: ./meshes/../meshes/b.obj\n  label: 7\n  class_name: coffee mug\n  symmetry: continuous\n"
                  "block: {mesh: " + abs + ", label: 65535, symmetry: discrete}\n");
  const ObjectLibrary lib = ObjectLibrary::load((dir / "lib" / "object_data.yaml").string());
  ASSERT_EQ(lib.size(), 3u);
  EXPECT_EQ(lib.objects()[0].name, "drill");  // file order
  const ObjectClass& mug = lib.get("mug");
  EXPECT_EQ(mug.label, 7);
  EXPECT_EQ(mug.class_name, "coffee mug");
  EXPECT_EQ(mug.symmetry, Symmetry::Continuous);
  EXPECT_EQ(fs::path(mug.mesh_path), fs::absolute(dir / "lib" / "meshes" / "b.obj").lexically_normal());
  EXPECT_EQ(lib.get("drill").class_name, "drill");  // defaults to the name
  EXPECT_EQ(lib.get("drill").symmetry, Symmetry::None);
  ASSERT_NE(lib.findLabel(65535), nullptr);
  EXPECT_EQ(lib.findLabel(65535)->name, "block");
  EXPECT_EQ(lib.findLabel(2), nullptr);
  EXPECT_EQ(lib.find("nothing"), nullptr);
  try {
    lib.get("nothing");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown object 'nothing' (known: drill, mug, block)"), std::string::npos)
        << e.what();
  }

  // Saved elsewhere, the paths are rewritten relative to the new file and resolve to the same meshes.
  fs::create_directories(dir / "copy" / "deeper");
  const std::string saved = (dir / "copy" / "deeper" / "objects.yaml").string();
  lib.save(saved);
  std::ifstream in(saved);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("../../lib/meshes/a.obj"), std::string::npos) << text;
  const ObjectLibrary back = ObjectLibrary::load(saved);
  ASSERT_EQ(back.size(), lib.size());
  for (size_t i = 0; i < lib.size(); ++i) {
    const ObjectClass &a = lib.objects()[i], &b = back.objects()[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.mesh_path, b.mesh_path);
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.class_name, b.class_name);
    EXPECT_EQ(a.symmetry, b.symmetry);
  }
}

TEST(ObjectLibrary, Errors) {
  const fs::path dir = libraryFolder("mesh_library_errors");
  auto expectError = [&](const std::string& yaml, const std::string& part) {
    const std::string e = loadError(dir, yaml);
    EXPECT_NE(e.find(part), std::string::npos) << "'" << part << "' not in: '" << e << "'";
    EXPECT_NE(e.find("object_data.yaml"), std::string::npos) << e;
  };
  expectError("a:\n  label: 1\n", "object_data.yaml:1: object 'a': missing 'mesh'");
  expectError("a:\n  mesh: meshes/a.obj\n", "object 'a': missing 'label'");
  expectError("a: {mesh: meshes/a.obj, label: 1}\nb: {mesh: meshes/b.obj, label: 1}\n",
              "object_data.yaml:2: object 'b': label 1 already used by object 'a'");
  expectError("a: {mesh: meshes/a.obj, label: 0}\n", "object 'a': label 0 out of range (1..65535)");
  expectError("a: {mesh: meshes/a.obj, label: 65536}\n", "label 65536 out of range");
  expectError("a: {mesh: meshes/a.obj, label: one}\n", "object 'a': label 'one' is not an integer");
  expectError("a: {mesh: meshes/nope.obj, label: 1}\n", "object 'a': mesh file '");
  expectError("a: {mesh: meshes/nope.obj, label: 1}\n", "nope.obj' not found");
  expectError("a: {mesh: meshes/a.obj, label: 1, symmetry: radial}\n", "object 'a': symmetry 'radial' is not one of");
  expectError("a: {mesh: meshes/a.obj, label: 1, colour: red}\n", "object 'a': unknown key 'colour'");
  expectError("a: {mesh: meshes/a.obj, label: 1}\na: {mesh: meshes/b.obj, label: 2}\n", "object_data.yaml:2: duplicate key 'a' (first at line 1)");
  expectError("a: [1, 2]\n", "object 'a': expected a map");
  expectError("- a\n- b\n", "expected a map of objects");
  expectError("a: {mesh: [unclosed\n", "YAML syntax error");
}

TEST(ObjectLibrary, FromFolderMatchesYcbVideoClassIds) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  VKLABEL_REQUIRE_DATA(meta_path, "ycbv-frames/000001-meta.json");
  const ObjectLibrary lib = ObjectLibrary::fromFolder(models.string());
  ASSERT_EQ(lib.size(), 21u);
  EXPECT_EQ(lib.get("002_master_chef_can").label, 1);
  EXPECT_EQ(lib.get("061_foam_brick").label, 21);
  for (const ObjectClass& o : lib.objects()) EXPECT_TRUE(fs::exists(o.mesh_path)) << o.mesh_path;

  std::ifstream in(meta_path);
  const nlohmann::json meta = nlohmann::json::parse(in);
  ASSERT_FALSE(meta["objects"].empty());
  for (const auto& o : meta["objects"]) {
    const ObjectClass* c = lib.find(o["name"].get<std::string>());
    ASSERT_NE(c, nullptr) << o["name"];
    EXPECT_EQ(c->label, o["class_id"].get<int>()) << o["name"];
  }

  // The folder library saves as a loadable object_data.yaml.
  const fs::path out = test::freshOutputDir("mesh_library_ycb") / "object_data.yaml";
  lib.save(out.string());
  const ObjectLibrary back = ObjectLibrary::load(out.string());
  ASSERT_EQ(back.size(), 21u);
  EXPECT_EQ(back.get("025_mug").label, 14);
  EXPECT_EQ(back.get("025_mug").mesh_path, lib.get("025_mug").mesh_path);
}

// Every YCB-Video object loads through the cache: sane size, no warnings (their meshes even
// contain "vn nan nan nan" lines, which count as missing normals).
TEST(MeshCache, AllYcbModels) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const ObjectLibrary lib = ObjectLibrary::fromFolder(models.string());
  mesh::MeshCache cache;
  for (const ObjectClass& o : lib.objects()) {
    std::vector<std::string> warnings;
    const auto m = cache.get(o, &warnings);
    EXPECT_TRUE(warnings.empty()) << o.name << ": " << warnings.front();
    EXPECT_EQ(m->triangles.size(), 16384u) << o.name;
    EXPECT_FALSE(m->texture.empty()) << o.name;
    for (const auto& n : m->normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-5f) << o.name;
  }
  EXPECT_EQ(cache.size(), 21u);
}

TEST(ObjectLibrary, FromFolderErrors) {
  const fs::path dir = test::freshOutputDir("mesh_library_folder");
  fs::create_directories(dir / "b_obj");
  fs::create_directories(dir / "a_obj" / "google_16k");
  fs::create_directories(dir / ".hidden");
  test::writeFile(dir / "b_obj" / "textured.obj", kTriangleObj);
  test::writeFile(dir / "a_obj" / "google_16k" / "textured.obj", kTriangleObj);
  const ObjectLibrary lib = ObjectLibrary::fromFolder(dir.string());
  ASSERT_EQ(lib.size(), 2u);
  EXPECT_EQ(lib.get("a_obj").label, 1);
  EXPECT_EQ(lib.get("b_obj").label, 2);
  fs::create_directories(dir / "c_empty");
  try {
    ObjectLibrary::fromFolder(dir.string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c_empty: no textured.obj"), std::string::npos) << e.what();
  }
}

TEST(MeshCache, LoadsOnceAndReportsWarningsOnce) {
  const fs::path dir = test::freshOutputDir("mesh_cache");
  test::writeFile(dir / "big.obj", "v 0 0 0\nv 100 0 0\nv 0 100 0\nf 1 2 3\n");  // millimetres
  mesh::MeshCache cache;
  std::vector<std::string> warnings;
  const auto a = cache.get((dir / "big.obj").string(), &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("looks like millimetres"), std::string::npos) << warnings[0];
  const auto b = cache.get((dir / "." / "big.obj").string(), &warnings);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(warnings.size(), 1u);
  EXPECT_EQ(cache.size(), 1u);
}

}  // namespace
}  // namespace vklabel
