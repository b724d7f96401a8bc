add_library(algorithms
  module_selector.cc
  random_agent.cc
  transition_batch.cc
  episode_store.cc
  module_replay.cc)
target_link_libraries(algorithms PUBLIC engine)
