# demvof_core: the solver library. Eigen, OpenMP, HDF5 (Open MPI build), toml++; no VTK, no Qt.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(DEMVOF_ALL_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
configure_file(demvof_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/demvof_config.hpp @ONLY)
# the commit is read at build time, not at configure time (see write_git_commit.cmake)
add_custom_target(demvof_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demvof_git_commit.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/write_git_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/demvof_git_commit.hpp
  COMMENT "" VERBATIM)

add_library(demvof_core STATIC
  common/error.cpp
  common/build_info.cpp
  grid/grid.cpp
  case/units.cpp
  case/schema.cpp
  case/case_loader.cpp
  case/geometry_keys.cpp
  flow/prescribed_flow.cpp
  vof/plic.cpp
  vof/initial_shape.cpp
  vof/vof_advection.cpp
  vof/curvature.cpp
  fluid/pressure_solver.cpp
  fluid/prosperetti.cpp
  fluid/fluid_boundary.cpp
  fluid/momentum_transport.cpp
  fluid/prescribed_porosity.cpp
  fluid/fluid_diagnostics.cpp
  fluid/two_phase_flow.cpp
  fluid/sealed_cells.cpp
  coupling/drag_law_registry.cpp
  coupling/porosity_kernel.cpp
  coupling/porosity_kernel_registry.cpp
  coupling/interpolation.cpp
  coupling/coupling_module.cpp
  coupling/self_induced_velocity.cpp
  turbulence/wall_layout.cpp
  turbulence/cell_transport.cpp
  turbulence/realizability.cpp
  turbulence/closure_k_epsilon.cpp
  turbulence/closure_rsm.cpp
  turbulence/closure_wale.cpp
  turbulence/turbulence_module.cpp
  io/hdf5_file.cpp
  io/checkpoint.cpp
  io/field_writer.cpp
  io/timeseries_writer.cpp
  io/summary_writer.cpp
  io/catalyst_keys.cpp
  solver/state.cpp
  solver/schedule.cpp
  solver/simulation.cpp
  solver/case_setup.cpp
  dem/particles.cpp
  dem/bed_file.cpp
  dem/contact_parameters.cpp
  dem/neighbor_list.cpp
  dem/distance_field.cpp
  dem/basset_history.cpp
  dem/dem_engine.cpp
  dem/force_pass.cpp
  dem/cpu_features.cpp
  dem/near_pair_walk.cpp
  dem/half_kick.cpp
  dem/contact_kernel_avx512.cpp
  dem/insertion.cpp
  dem/dem_module.cpp
)
# one file per model in these folders, each registered by a line of a .def list beside it
# (coupling/drag_laws.def, coupling/porosity_kernels.def)
file(GLOB DEMVOF_MODEL_SOURCES CONFIGURE_DEPENDS coupling/drag/*.cpp coupling/porosity/*.cpp)
target_sources(demvof_core PRIVATE ${DEMVOF_MODEL_SOURCES})
target_include_directories(demvof_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(demvof_core demvof_git_commit)
target_include_directories(demvof_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(demvof_core
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PkgConfig::TOMLPP nlohmann_json::nlohmann_json
         ${HDF5_C_LIBRARIES} MPI::MPI_C
  PRIVATE demvof_warnings)
target_compile_definitions(demvof_core PUBLIC ${HDF5_DEFINITIONS})
# The batched contact kernel vectorises only when its square roots need not set errno
# and its masked divisions may be evaluated for every lane (nothing here reads errno or
# the floating-point exception flags).
set_source_files_properties(dem/dem_engine.cpp dem/force_pass.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# The near lists' walk computes the pairs' separations and distances as the force loop
# does, and the half kick its velocities as the fluid-coupled kick, to the last bit, in
# vectors or not: no multiply and add fused into one rounding.
set_source_files_properties(dem/near_pair_walk.cpp dem/half_kick.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The pairs' kernel in AVX-512 vectors: this file alone is compiled for AVX-512 (its
# instantiations are internal to it), and the engine calls it only where the processor
# runs it. Off x86-64 it is compiled plainly, says so (avx512_contact_kernel_built) and the
# engine keeps to the portable kernel.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(dem/contact_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-march=x86-64-v4;-fno-math-errno;-fno-trapping-math")
endif()
set_target_properties(demvof_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
