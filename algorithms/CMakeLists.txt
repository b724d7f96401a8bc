add_library(algorithms
  nn/activation.cc
  nn/adam.cc
  nn/gemm.cc
  nn/gemm_config.cc
  nn/onednn_gemm.cc
  nn/mlp.cc
  nn/normalizer.cc
  models/gaussian_ensemble.cc
  models/model_rollout.cc
  learners/ddpg.cc
  learners/exploration.cc
  learners/goal_proposer.cc
  replay/transition_batch.cc
  replay/episode_store.cc
  replay/module_replay.cc
  replay/flat_replay.cc
  curriculum/module_selector.cc
  agents/learner_common.cc
  agents/ddpg_agent_core.cc
  agents/random_agent.cc
  agents/curious_agent.cc
  agents/mg_me_agent.cc
  agents/flat_her_agent.cc
  agents/fgrs.cc
  agents/im3hrl_agent.cc
  agents/im3hrl_model.cc)
target_link_libraries(algorithms PUBLIC engine)
if(IM3HRL_HAVE_ONEDNN)
  target_link_libraries(algorithms PRIVATE DNNL::dnnl OpenMP::OpenMP_CXX)
  target_compile_definitions(algorithms PRIVATE IM3HRL_HAVE_ONEDNN=1)
else()
  target_compile_definitions(algorithms PRIVATE IM3HRL_HAVE_ONEDNN=0)
endif()
