include(GoogleTest)

# One test binary per source folder, mirroring it file for file.
function(im3hrl_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    IM3HRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    IM3HRL_BINARY="$<TARGET_FILE:im3hrl>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

im3hrl_test(engine_test
  SOURCES
    engine/rng_test.cc
    engine/spec_test.cc
    engine/trial_runner_test.cc
    engine/result_writer_test.cc
    engine/progress_test.cc
  LIBS experiments)

im3hrl_test(experiments_test
  SOURCES
    experiments/cli_test.cc
  LIBS experiments)
add_dependencies(experiments_test im3hrl)

im3hrl_test(algorithms_test
  SOURCES
    algorithms/module_selector_test.cc
    algorithms/module_replay_test.cc
    algorithms/ddpg_test.cc
    algorithms/curious_agent_test.cc
    algorithms/mg_me_agent_test.cc
    algorithms/flat_her_agent_test.cc
    algorithms/nn/mlp_test.cc
    algorithms/nn/mlp_fit_test.cc
    algorithms/nn/adam_test.cc
    algorithms/nn/normalizer_test.cc
    algorithms/nn/gaussian_ensemble_test.cc
    algorithms/nn/serialization_test.cc
  LIBS algorithms sim)

# Its own binary: it replaces malloc to count allocations, which must not affect other tests.
im3hrl_test(algorithms_allocation_test
  SOURCES
    algorithms/nn/allocation_test.cc
  LIBS algorithms)

im3hrl_test(sim_test
  SOURCES
    sim/point_mass_env_test.cc
    sim/modular_fetch_task_test.cc
  LIBS sim)

# Benchmark-only programs (never dependencies of the engine or the tests).
add_subdirectory(bench)
