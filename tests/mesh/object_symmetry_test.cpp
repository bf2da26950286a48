// The object library's symmetry data: symmetry_axis / symmetry_offset / symmetry_transforms, their
// defaults (z through the bounding box centre), round trip through save(), and errors.
#include <gtest/gtest.h>

#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include <fstream>
#include <sstream>

#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using mesh::ObjectLibrary;

// A triangle whose bounding box is [0, 0.1] x [0.2, 0.4] x [0, 0]: centre (0.05, 0.3, 0).
const char* kTriangleObj = "v 0 0.2 0\nv 0.1 0.2 0\nv 0 0.4 0\nf 1 2 3\n";

fs::path writeLibrary(const std::string& name, const std::string& yaml) {
  const fs::path dir = test::freshOutputDir(name);
  test::writeFile(dir / "t.obj", kTriangleObj);
  test::writeFile(dir / "object_data.yaml", yaml);
  return dir / "object_data.yaml";
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string loadError(const std::string& yaml) {
  try {
    ObjectLibrary::load(writeLibrary("mesh_symmetry_errors", yaml).string());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ObjectSymmetry, KeysDefaultsAndRoundTrip) {
  const fs::path path = writeLibrary("mesh_symmetry_keys",
                                     "can: {mesh: t.obj, label: 1, symmetry: continuous}\n"
                                     "tilted:\n  mesh: t.obj\n  label: 2\n  symmetry: continuous\n"
                                     "  symmetry_axis: [0, 1, 0]\n  symmetry_offset: [0.01, 0, -0.02]\n"
                                     "box:\n  mesh: t.obj\n  label: 3\n  symmetry: discrete\n"
                                     "  symmetry_transforms:\n"
                                     "    - [-1, 0, 0, 0.1,  0, -1, 0, 0.6,  0, 0, 1, 0,  0, 0, 0, 1]\n"
                                     "old: {mesh: t.obj, label: 4, symmetry: discrete}\n"
                                     "plain: {mesh: t.obj, label: 5}\n");
  const ObjectLibrary lib = ObjectLibrary::load(path.string());
  const Mesh tri = mesh::loadMesh((path.parent_path() / "t.obj").string());

  // No axis or offset: the z axis through the centre of the mesh's bounding box.
  const ObjectSymmetries can = mesh::objectSymmetries(lib.get("can"), tri);
  ASSERT_EQ(can.continuous.size(), 1u);
  EXPECT_TRUE(can.discrete.empty());
  EXPECT_TRUE(can.continuous[0].axis.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(can.continuous[0].offset.isApprox(Eigen::Vector3d(0.05, 0.3, 0), 1e-6)) << can.continuous[0].offset;

  const ObjectSymmetries tilted = mesh::objectSymmetries(lib.get("tilted"), tri);
  ASSERT_EQ(tilted.continuous.size(), 1u);
  EXPECT_EQ(tilted.continuous[0].axis, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(tilted.continuous[0].offset, Eigen::Vector3d(0.01, 0, -0.02));

  const ObjectSymmetries box = mesh::objectSymmetries(lib.get("box"), tri);
  ASSERT_EQ(box.discrete.size(), 1u);
  EXPECT_TRUE(box.continuous.empty());
  EXPECT_TRUE(box.discrete[0].linear().isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()));
  EXPECT_EQ(box.discrete[0].translation(), Eigen::Vector3d(0.1, 0.6, 0));

  // `symmetry: discrete` without transforms stays valid (libraries written before the key).
  EXPECT_EQ(lib.get("old").symmetry, Symmetry::Discrete);
  EXPECT_TRUE(lib.get("old").symmetries.empty());
  EXPECT_TRUE(lib.get("plain").symmetries.empty());

  const fs::path copy = path.parent_path() / "copy.yaml";
  lib.save(copy.string());
  const ObjectLibrary again = ObjectLibrary::load(copy.string());
  for (const char* name : {"can", "tilted", "box", "old", "plain"}) {
    const ObjectSymmetries a = mesh::objectSymmetries(lib.get(name), tri);
    const ObjectSymmetries b = mesh::objectSymmetries(again.get(name), tri);
    ASSERT_EQ(a.continuous.size(), b.continuous.size()) << name;
    ASSERT_EQ(a.discrete.size(), b.discrete.size()) << name;
    for (size_t i = 0; i < a.continuous.size(); ++i) {
      EXPECT_EQ(a.continuous[i].axis, b.continuous[i].axis) << name;
      EXPECT_EQ(a.continuous[i].offset, b.continuous[i].offset) << name;
    }
    for (size_t i = 0; i < a.discrete.size(); ++i) EXPECT_EQ(a.discrete[i].matrix(), b.discrete[i].matrix()) << name;
  }
  // Defaults stay implicit: the can's entry is still just `symmetry: continuous`.
  EXPECT_EQ(readText(copy).find("symmetry_offset: [0.05"), std::string::npos);
}

TEST(ObjectSymmetry, ErrorsNameFileLineAndObject) {
  const auto expectError = [](const std::string& yaml, const std::string& part) {
    const std::string e = loadError(yaml);
    EXPECT_NE(e.find(part), std::string::npos) << "'" << part << "' not in: " << e;
    EXPECT_NE(e.find("object_data.yaml:"), std::string::npos) << e;
  };
  expectError("a: {mesh: t.obj, label: 1, symmetry: continuous, symmetry_axis: [0, 0]}\n",
              "object 'a': 'symmetry_axis' ([x, y, z], object frame) must be a list of 3 numbers (it has 2)");
  expectError("a: {mesh: t.obj, label: 1, symmetry: continuous, symmetry_axis: [0, 0, 0]}\n",
              "'symmetry_axis' is zero");
  expectError("a: {mesh: t.obj, label: 1, symmetry: continuous, symmetry_offset: [0, x, 0]}\n",
              "element 2 is not a number");
  expectError("a: {mesh: t.obj, label: 1, symmetry_axis: [0, 0, 1]}\n",
              "object 'a': 'symmetry_axis' needs 'symmetry: continuous'");
  expectError("a: {mesh: t.obj, label: 1, symmetry: discrete, symmetry_offset: [0, 0, 1]}\n",
              "'symmetry_offset' needs 'symmetry: continuous'");
  expectError("a:\n  mesh: t.obj\n  label: 1\n  symmetry_transforms: [[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]]\n",
              "object_data.yaml:4: object 'a': 'symmetry_transforms' needs 'symmetry: discrete'");
  expectError("a: {mesh: t.obj, label: 1, symmetry: discrete, symmetry_transforms: [[1, 0, 0]]}\n",
              "'symmetry_transforms' entry 1 (4x4 row-major, metres) must be a list of 16 numbers");
  expectError("a: {mesh: t.obj, label: 1, symmetry: discrete, symmetry_transforms: "
              "[[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]]}\n",
              "'symmetry_transforms' entry 2 is not a rotation");
  expectError("a: {mesh: t.obj, label: 1, symmetry: discrete, symmetry_transforms: []}\n",
              "'symmetry_transforms' must be a list of 4x4 transforms");
}

TEST(ObjectSymmetry, AddedInCodeGetsTheDefaults) {
  const fs::path path = writeLibrary("mesh_symmetry_add", "a: {mesh: t.obj, label: 1}\n");
  ObjectLibrary lib = ObjectLibrary::load(path.string());
  ObjectClass can{.name = "can", .mesh_path = (path.parent_path() / "t.obj").string(), .label = 2};
  can.symmetry = Symmetry::Continuous;
  lib.add(can);
  const ObjectSymmetries s = mesh::objectSymmetries(lib.get("can"), mesh::loadMesh(lib.get("can").mesh_path));
  ASSERT_EQ(s.continuous.size(), 1u);
  EXPECT_TRUE(s.continuous[0].offset.isApprox(Eigen::Vector3d(0.05, 0.3, 0), 1e-6));

  ObjectClass wrong{.name = "wrong", .mesh_path = can.mesh_path, .label = 3};
  wrong.symmetries.discrete.push_back(Eigen::Isometry3d::Identity());
  EXPECT_THROW(lib.add(wrong), Error);
}

}  // namespace
}  // namespace vklabel
