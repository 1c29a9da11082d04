# Run output: HDF5 frames with an XDMF index, probe CSV, JSON summary, and the read side for tools.
# HDF5 stays here.
add_library(slosh_output frame_writer.cpp run_reader.cpp)
target_link_libraries(slosh_output PUBLIC slosh_core PRIVATE hdf5::hdf5)
