# Scene files: strict TOML -> options structs, and the walls those describe. toml11 stays here.
add_library(slosh_scene scene.cpp build.cpp)
target_link_libraries(slosh_scene PUBLIC slosh_engine slosh_geometry PRIVATE toml11::toml11)
