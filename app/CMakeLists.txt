add_executable(demvof main.cpp commands.cpp bench.cpp bench_catalyst.cpp geometry_command.cpp)
target_link_libraries(demvof PRIVATE demvof_core demvof_geometry CLI11::CLI11 demvof_warnings)
set_target_properties(demvof PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(demvof PRIVATE DEMVOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # bench stirred-tank reads the project cases
if(DEMVOF_WITH_CATALYST)
  target_link_libraries(demvof PRIVATE demvof_catalyst)
  target_compile_definitions(demvof PRIVATE DEMVOF_HAVE_CATALYST)
endif()
