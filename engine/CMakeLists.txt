# The MPS engine: model, state, neighbour search, operators, wall models, PPE, time step.
add_library(slosh_engine
  options.cpp
  motion.cpp
  model.cpp
  neighbours.cpp
  walls.cpp
  kernel_sums.cpp
  seeding.cpp
  probes.cpp
  tank_probes.cpp
  amg.cpp
  ppe.cpp
  simulation.cpp
)
target_link_libraries(slosh_engine PUBLIC slosh_core slosh_geometry Eigen3::Eigen)
