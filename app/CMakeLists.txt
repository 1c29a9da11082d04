# The slosh command line.
add_executable(slosh main.cpp run.cpp check_mesh.cpp render.cpp)
target_link_libraries(slosh PRIVATE slosh_scene slosh_output slosh_engine slosh_render CLI11::CLI11)
set_target_properties(slosh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
