add_library(algorithms
  module_selector.cc
  random_agent.cc
  transition_batch.cc
  episode_store.cc
  module_replay.cc
  ddpg.cc
  curious_agent.cc
  mg_me_agent.cc
  exploration.cc
  nn/activation.cc
  nn/adam.cc
  nn/gaussian_ensemble.cc
  nn/gemm.cc
  nn/mlp.cc
  nn/normalizer.cc)
target_link_libraries(algorithms PUBLIC engine)
