add_library(algorithms
  module_selector.cc
  random_agent.cc)
target_link_libraries(algorithms PUBLIC engine)
