cmake_minimum_required(VERSION 3.20)
# C is enabled because FindMPI's C component (needed by ParaView's exported targets
# and by the Open MPI build of HDF5) requires it.
project(demvof VERSION 0.1.0 LANGUAGES C CXX)

option(DEMVOF_WITH_CATALYST "Build the ParaView Catalyst adaptor" ON)
option(DEMVOF_WITH_GUI "Build the Qt case editor demvof-gui" ON)
option(DEMVOF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DEMVOF_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# One warning policy for every project target (not for third-party headers).
add_library(demvof_warnings INTERFACE)
target_compile_options(demvof_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion
  # designated initializers of KeySpec leave the other members at their defaults on purpose
  -Wno-missing-field-initializers
  # GCC 12 false positive in std::string concatenation (GCC bug 105329)
  -Wno-restrict)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CGAL REQUIRED)

# ParaView links the Open MPI build of HDF5; the project's own HDF5 I/O must use the
# same build so that one HDF5 is loaded per process. The order below is the one that
# makes ParaView's exported VTK targets resolve: MPI and HDF5 first, then ParaView.
find_package(MPI REQUIRED COMPONENTS C)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C HL)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "demvof needs the Open MPI build of HDF5 (libhdf5-openmpi-dev), "
                      "the one ParaView links; found a serial HDF5 at ${HDF5_INCLUDE_DIRS}")
endif()

if(DEMVOF_WITH_CATALYST OR DEMVOF_WITH_GUI)
  find_package(Freetype REQUIRED)
  find_package(X11 REQUIRED)
  find_package(GLEW REQUIRED)
  find_package(LibXml2 REQUIRED)
  find_package(Boost REQUIRED)
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/paraview-5.11/vtk)
  find_package(NetCDF REQUIRED)
  find_package(ParaView 5.11 REQUIRED COMPONENTS Catalyst PythonCatalyst)
endif()

add_subdirectory(core)
add_subdirectory(geometry)
if(DEMVOF_WITH_CATALYST)
  add_subdirectory(catalyst)
endif()
add_subdirectory(app)
if(DEMVOF_WITH_GUI)
  add_subdirectory(gui)
endif()
if(DEMVOF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMVOF_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
