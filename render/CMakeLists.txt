# Off-screen rendering of run frames. Reads output/ (frames, walls, poses); nothing depends on it
# but the command line. OSMesa stays in gl_context.cpp, libpng and libjpeg in image_io.cpp, and
# toml11 (the scene's [render] table) in settings.cpp.
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(slosh_render
  gl_context.cpp
  gl_load.cpp
  gl_util.cpp
  camera.cpp
  colormap.cpp
  font.cpp
  image_io.cpp
  sphere_pass.cpp
  wall_pass.cpp
  surface_pass.cpp
  renderer.cpp
  compare.cpp
  settings.cpp
  commands.cpp
  mesh_preview.cpp
)
target_link_libraries(slosh_render
  PUBLIC slosh_output slosh_core Eigen3::Eigen
  PRIVATE PNG::PNG JPEG::JPEG toml11::toml11 ${CMAKE_DL_LIBS})
# OSMesa's header only: the library is opened at run time (gl_context.cpp).
target_include_directories(slosh_render PRIVATE ${OSMESA_INCLUDE_DIRS})
