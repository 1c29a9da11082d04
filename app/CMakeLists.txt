# The slosh command line.
set(SLOSH_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/version_info.cpp)
add_custom_target(slosh_version_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${SLOSH_VERSION_CPP} -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${SLOSH_VERSION_CPP}
  COMMENT "Recording the build's commit")
add_executable(slosh main.cpp run.cpp check_mesh.cpp render.cpp ${SLOSH_VERSION_CPP})
add_dependencies(slosh slosh_version_info)
target_include_directories(slosh PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(slosh PRIVATE slosh_scene slosh_output slosh_engine slosh_render CLI11::CLI11)
set_target_properties(slosh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
