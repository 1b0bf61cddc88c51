# demvof_catalyst: the state as VTK data (ParaView's VTK) and the Catalyst adaptor that
# runs the Python pipelines of catalyst/pipelines/ (or a user's) during a run.
add_library(demvof_catalyst STATIC state_to_vtk.cpp pipeline_runner.cpp catalyst_adaptor.cpp virtual_display.cpp movie.cpp)
target_include_directories(demvof_catalyst PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(demvof_catalyst
  PUBLIC demvof_core VTK::CommonDataModel VTK::CommonCore
  PRIVATE ParaView::Catalyst ParaView::PythonCatalyst demvof_warnings)
target_compile_definitions(demvof_catalyst PRIVATE DEMVOF_PIPELINE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/pipelines")
