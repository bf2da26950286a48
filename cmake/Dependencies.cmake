# Every dependency is a Debian package; tools/setup.sh installs them all.
# Each failure names the package to install.
macro(vklabel_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "vklabel needs ${pkg}: install the Debian package '${debian}' (or run tools/setup.sh)")
  endif()
endmacro()

vklabel_require(Eigen3 libeigen3-dev 3.3 NO_MODULE)
vklabel_require(Vulkan libvulkan-dev)
vklabel_require(PNG libpng-dev)
vklabel_require(ZLIB zlib1g-dev)
vklabel_require(nlohmann_json nlohmann-json3-dev)
vklabel_require(yaml-cpp libyaml-cpp-dev)
vklabel_require(CLI11 libcli11-dev)
vklabel_require(Threads libc6-dev)
vklabel_require(nanoflann libnanoflann-dev)
vklabel_require(meshoptimizer libmeshoptimizer-dev)

find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG IMPORTED_TARGET libturbojpeg)
if(NOT TURBOJPEG_FOUND)
  message(FATAL_ERROR "vklabel needs libturbojpeg: install the Debian package 'libturbojpeg0-dev'")
endif()
pkg_check_modules(LIBDEFLATE IMPORTED_TARGET libdeflate)
if(NOT LIBDEFLATE_FOUND)
  message(FATAL_ERROR "vklabel writes colour and depth PNGs with libdeflate: install the Debian package 'libdeflate-dev'")
endif()

find_program(GLSLC glslc)
if(NOT GLSLC)
  message(FATAL_ERROR "vklabel compiles its shaders at build time with glslc: install the Debian package 'glslc'")
endif()

# yaml-cpp 0.7 on Debian exports the plain 'yaml-cpp' target.
if(TARGET yaml-cpp AND NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)
endif()
