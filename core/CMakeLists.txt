# Header-only basics every library shares: error channels, the parallel seam, timers, array sizing.
add_library(slosh_core INTERFACE)
target_include_directories(slosh_core INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(slosh_core INTERFACE OpenMP::OpenMP_CXX fmt::fmt slosh_warnings)
