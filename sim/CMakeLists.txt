add_library(sim
  perturbation.cc
  point_mass_env.cc
  modular_fetch_task.cc)
target_link_libraries(sim PUBLIC engine SimTKsimbody)
