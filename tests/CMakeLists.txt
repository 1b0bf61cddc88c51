find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(demvof_tests
  test_case_input.cpp
  test_plic.cpp
  test_grid.cpp
  test_vof.cpp
  test_restart.cpp
  test_run_control.cpp
  test_io.cpp
  test_geometry.cpp
  test_dem_contact.cpp
  test_dem_module.cpp
  test_dem_near_walk.cpp
  test_dem_half_kick.cpp
  test_pressure_solver.cpp
  test_curvature.cpp
  test_prosperetti.cpp
  test_two_phase.cpp
  test_tank_parts.cpp
  test_voxelize.cpp
  test_drag_models.cpp
  test_self_induced_velocity.cpp
  test_porosity_kernel.cpp
  test_coupling.cpp
  test_tank_geometry.cpp
  test_turbulence.cpp
  test_particle_walls.cpp
  test_landing_step.cpp
  test_impeller_near_faces.cpp
  test_blade_porosity.cpp
  test_stirred_tank_full.cpp
)
target_link_libraries(demvof_tests PRIVATE demvof_core demvof_geometry GTest::gtest_main demvof_warnings)
target_compile_definitions(demvof_tests PRIVATE
  DEMVOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DEMVOF_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/test-output")
# Labels: unit (fast), validation (long physics runs, CI runs their short form), cli,
# catalyst, dev (code rules); a plain ctest runs them all.
if(DEMVOF_WITH_CATALYST)
  target_sources(demvof_tests PRIVATE test_catalyst_data.cpp)
  target_link_libraries(demvof_tests PRIVATE demvof_catalyst)
endif()
# ctest -j runs tests side by side on few cores: OpenMP threads that spin at barriers
# would then steal each other's cores (measured 5x slower); passive waiting sleeps.
set(DEMVOF_TEST_ENV "OMP_WAIT_POLICY=PASSIVE")
gtest_discover_tests(demvof_tests PROPERTIES LABELS unit ENVIRONMENT "${DEMVOF_TEST_ENV}" DISCOVERY_TIMEOUT 60)
# The DEM engine's tests again with the portable kernels: where the processor has AVX-512
# the runs above take the AVX-512 near-list walk and contact kernel (cpu_features.hpp).
add_test(NAME dem_portable_kernels
         COMMAND demvof_tests --gtest_filter=DemContact.*:DemNeighbors.*:DemPeriodic.*:DemTypes.*:DemModule.*:DemHalfKick.*)
set_tests_properties(dem_portable_kernels PROPERTIES LABELS unit TIMEOUT 600
                     ENVIRONMENT "${DEMVOF_TEST_ENV};DEMVOF_NO_AVX512=1")

# Channel profiles for docs/validation.md section 9 (scripts/validation/turbulence_validation.py)
add_executable(demvof_turbulence_report validation/turbulence_report.cpp)
target_link_libraries(demvof_turbulence_report PRIVATE demvof_core demvof_warnings)
target_compile_definitions(demvof_turbulence_report PRIVATE DEMVOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(demvof_turbulence_report PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_test(NAME validation_turbulence_channel
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/turbulence_validation.py
                 $<TARGET_FILE:demvof_turbulence_report> --check)
set_tests_properties(validation_turbulence_channel PROPERTIES LABELS validation TIMEOUT 600 ENVIRONMENT "${DEMVOF_TEST_ENV}")

# Long physics runs written as GoogleTest cases (label validation, in their short form).
add_executable(demvof_validation_tests test_rotating_tank.cpp)
target_link_libraries(demvof_validation_tests PRIVATE demvof_core demvof_geometry GTest::gtest_main demvof_warnings)
target_compile_definitions(demvof_validation_tests PRIVATE DEMVOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(demvof_validation_tests PROPERTIES LABELS validation TIMEOUT 900 ENVIRONMENT "${DEMVOF_TEST_ENV}"
                     DISCOVERY_TIMEOUT 60)

# The data set test_io leaves behind is read by ParaView itself.
add_test(NAME io_write_paraview_dataset
         COMMAND demvof_tests --gtest_filter=Io.WritesTheDataSetThatParaViewReads)
set_tests_properties(io_write_paraview_dataset PROPERTIES FIXTURES_SETUP pv_dataset LABELS unit)
find_program(PVPYTHON pvpython REQUIRED)
add_test(NAME paraview_reads_xdmf
         COMMAND ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/paraview/read_xdmf.py ${CMAKE_CURRENT_BINARY_DIR}/test-output/xdmf)
set_tests_properties(paraview_reads_xdmf PROPERTIES FIXTURES_REQUIRED pv_dataset LABELS unit)

foreach(t exit_codes interrupt demo_short)
  add_test(NAME cli_${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${t}.sh $<TARGET_FILE:demvof> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_${t} PROPERTIES LABELS cli TIMEOUT 300 ENVIRONMENT "${DEMVOF_TEST_ENV}")
endforeach()

# Validation (physics runs). CI runs the short form; the full form regenerates the docs:
#   scripts/validation/vof_transport.py build/demvof --check --write
# Debian's interpreter (its python3-matplotlib), not whatever python3 comes first on PATH
find_program(DEMVOF_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEMVOF_PYTHON3)
  find_program(DEMVOF_PYTHON3 python3 REQUIRED)
endif()
# no function in core/ longer than 120 lines (docs/developing.md, code rules)
add_test(NAME dev_longest_functions
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/dev/longest-functions.py core --top 5 --max 120)
set_tests_properties(dev_longest_functions PROPERTIES LABELS dev TIMEOUT 60)
add_test(NAME validation_vof_transport
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/vof_transport.py $<TARGET_FILE:demvof> --short --check)
set_tests_properties(validation_vof_transport PROPERTIES LABELS validation TIMEOUT 600 ENVIRONMENT "${DEMVOF_TEST_ENV}")
# the paper's single-particle sedimentation, two of the four viscosities (about 30 s)
add_test(NAME validation_coupling_sedimentation
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/coupling_validation.py $<TARGET_FILE:demvof> --short --check)
set_tests_properties(validation_coupling_sedimentation PROPERTIES LABELS validation TIMEOUT 600 ENVIRONMENT "${DEMVOF_TEST_ENV}")
# the porosity models' stability map at h/d = 1 (about 60 s): the central kernel must fail
# where the dual grid stays bounded
add_test(NAME validation_stability_map
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/stability_map.py $<TARGET_FILE:demvof> --short --check)
set_tests_properties(validation_stability_map PROPERTIES LABELS validation TIMEOUT 900 ENVIRONMENT "${DEMVOF_TEST_ENV}")

if(DEMVOF_WITH_GUI)
  add_test(NAME cli_gui COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/gui.sh $<TARGET_FILE:demvof-gui>
                                ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/test-output/gui)
  set_tests_properties(cli_gui PROPERTIES LABELS cli TIMEOUT 120)
endif()

# Catalyst end to end, with DISPLAY unset: images checked by pixel statistics, a state
# saved by ParaView run unchanged, a Catalyst Live client (tests/catalyst/catalyst_tests.py)
if(DEMVOF_WITH_CATALYST)
  foreach(t images user_script live)
    add_test(NAME catalyst_${t}
             COMMAND ${DEMVOF_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/catalyst/catalyst_tests.py ${t} $<TARGET_FILE:demvof>
                     ${PVPYTHON} ${CMAKE_CURRENT_BINARY_DIR}/test-output/catalyst-${t})
    set_tests_properties(catalyst_${t} PROPERTIES LABELS catalyst TIMEOUT 600 ENVIRONMENT "${DEMVOF_TEST_ENV}")
  endforeach()
endif()

# DEM contact report for docs/validation.md (scripts/validation/dem_contact.py)
add_executable(demvof_dem_report validation/dem_contact_report.cpp)
target_link_libraries(demvof_dem_report PRIVATE demvof_core demvof_warnings)
set_target_properties(demvof_dem_report PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_test(NAME validation_dem_contact
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/dem_contact.py $<TARGET_FILE:demvof_dem_report>)
set_tests_properties(validation_dem_contact PROPERTIES LABELS validation TIMEOUT 600 ENVIRONMENT "${DEMVOF_TEST_ENV}")
add_test(NAME validation_dem_poured_bed
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/dem_contact.py $<TARGET_FILE:demvof_dem_report>
                 --bed 10000 --check)
set_tests_properties(validation_dem_poured_bed PROPERTIES LABELS validation TIMEOUT 1200 ENVIRONMENT "${DEMVOF_TEST_ENV}")
add_test(NAME validation_dem_repose
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/dem_contact.py $<TARGET_FILE:demvof_dem_report>
                 --repose 3000 --check)
set_tests_properties(validation_dem_repose PROPERTIES LABELS validation TIMEOUT 1200 ENVIRONMENT "${DEMVOF_TEST_ENV}")

# Two-phase flow validation (scripts/validation/fluid_validation.py): the short form
# runs in CI, `--full` regenerates docs/validation.md section 6.
add_executable(demvof_prosperetti validation/prosperetti_table.cpp)
target_link_libraries(demvof_prosperetti PRIVATE demvof_core demvof_warnings)
set_target_properties(demvof_prosperetti PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_test(NAME validation_fluid
         COMMAND ${DEMVOF_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/validation/fluid_validation.py
                 $<TARGET_FILE:demvof> $<TARGET_FILE:demvof_prosperetti> --check)
set_tests_properties(validation_fluid PROPERTIES LABELS validation TIMEOUT 1200 ENVIRONMENT "${DEMVOF_TEST_ENV}")
