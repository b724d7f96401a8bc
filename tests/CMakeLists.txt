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

# The engine alone, with a fake env and agent (tests/engine/fake_*.h) instead of sim/ and
# algorithms/: a test that needs the whole program belongs in experiments_test.
im3hrl_test(engine_test
  SOURCES
    engine/rng_test.cc
    engine/choice_test.cc
    engine/chunk_reducer_test.cc
    engine/spec_test.cc
    engine/trial_runner_test.cc
    engine/experiment_runner_test.cc
    engine/hdf5_util_test.cc
    engine/result_writer_test.cc
    engine/output_lock_test.cc
    engine/content_digest_test.cc
    engine/spec_diff_test.cc
    engine/checkpoint_dir_test.cc
    engine/result_reuse_test.cc
    engine/final_evaluation_test.cc
    engine/progress_test.cc
    engine/parallel_for_test.cc
    engine/team_test.cc
  LIBS engine)

im3hrl_test(experiments_test
  SOURCES
    experiments/cli_test.cc
    experiments/spec_defaults_test.cc
    experiments/spec_include_test.cc
    experiments/validate_messages_test.cc
    experiments/bad_input_test.cc
    experiments/expert_commands_test.cc
    experiments/shard_merge_test.cc
    experiments/checkpoint_test.cc
    experiments/faults_test.cc
    experiments/mpi_test.cc
    experiments/fuzz_inputs_test.cc
    ${CMAKE_SOURCE_DIR}/fuzz/fuzz_inputs.cc
  LIBS experiments)
add_dependencies(experiments_test im3hrl)
# A full disk on demand for faults_test.cc (LD_PRELOAD; a sanitizer's runtime must come first,
# so the sanitizer build leaves those cases out).
add_library(im3hrl_enospc_preload MODULE faults/enospc_preload.c)
target_link_libraries(im3hrl_enospc_preload PRIVATE ${CMAKE_DL_LIBS})
if(NOT IM3HRL_SANITIZE)
  add_dependencies(experiments_test im3hrl_enospc_preload)
  target_compile_definitions(experiments_test PRIVATE
    IM3HRL_FAULT_PRELOAD="$<TARGET_FILE:im3hrl_enospc_preload>")
endif()
if(IM3HRL_HAVE_MPI)
  target_compile_definitions(experiments_test PRIVATE IM3HRL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

im3hrl_test(algorithms_test
  SOURCES
    algorithms/curriculum/module_selector_test.cc
    algorithms/replay/episode_store_test.cc
    algorithms/replay/module_replay_test.cc
    algorithms/replay/replay_state_test.cc
    algorithms/learners/ddpg_test.cc
    algorithms/learners/exploration_test.cc
    algorithms/learners/goal_proposer_test.cc
    algorithms/agents/curious_agent_test.cc
    algorithms/agents/mg_me_agent_test.cc
    algorithms/agents/flat_her_agent_test.cc
    algorithms/agents/learner_common_test.cc
    algorithms/agents/ddpg_agent_core_test.cc
    algorithms/agents/fgrs_test.cc
    algorithms/agents/im3hrl_agent_test.cc
    algorithms/agents/rollout_lanes_test.cc
    algorithms/nn/mlp_test.cc
    algorithms/nn/mlp_fit_test.cc
    algorithms/nn/adam_test.cc
    algorithms/nn/normalizer_test.cc
    algorithms/models/gaussian_ensemble_test.cc
    algorithms/models/model_rollout_test.cc
    algorithms/nn/serialization_test.cc
    algorithms/nn/gemm_backend_test.cc
  LIBS algorithms sim)
if(IM3HRL_HAVE_ONEDNN)
  # The thread-count test sets OpenMP's thread count around oneDNN calls.
  target_link_libraries(algorithms_test PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(algorithms_test PRIVATE IM3HRL_TEST_OPENMP=1)
endif()

# The allocation counters replace malloc/operator new, which cannot work under ASan's allocator:
# scripts/test-sanitizers.sh sets IM3HRL_SANITIZE and leaves them out.
option(IM3HRL_SANITIZE "a sanitizer build: leave out the allocation-counting tests" OFF)
if(NOT IM3HRL_SANITIZE)
# Its own binary: it replaces malloc to count allocations, which must not affect other tests.
im3hrl_test(algorithms_allocation_test
  SOURCES
    algorithms/nn/allocation_test.cc
  LIBS algorithms)

# Its own binary for the same reason: ModelRollout's steady state must allocate nothing.
im3hrl_test(models_allocation_test
  SOURCES
    algorithms/models/model_rollout_allocation_test.cc
  LIBS algorithms)

im3hrl_test(agents_allocation_test
  SOURCES
    algorithms/agents/fgrs_allocation_test.cc
  LIBS algorithms sim)
endif()

im3hrl_test(sim_test
  SOURCES
    sim/fixtures/point_mass_env_test.cc
    sim/task/modular_fetch_task_test.cc
    sim/task/modular_fetch_env_test.cc
    sim/arm/fetch_arm_test.cc
    sim/tools/scripted_test.cc
    sim/task/fetch_experts_test.cc
    sim/tools/action_csv_test.cc
    sim/task/placements_test.cc
    sim/tools/render_test.cc
  LIBS sim)

# Tests of sim/ internals that include Simbody headers: like the sim library, they must be
# compiled with NDEBUG undefined (see sim/CMakeLists.txt).
im3hrl_test(sim_internal_test
  SOURCES
    sim/arm/internal/box_contact_test.cc
    sim/arm/internal/robot_dynamics_test.cc
  LIBS sim)
target_compile_options(sim_internal_test PRIVATE -UNDEBUG)

if(NOT IM3HRL_SANITIZE)
# Its own binary: it replaces operator new to count allocations per env step.
im3hrl_test(sim_allocation_test
  SOURCES
    sim/arm/fetch_arm_alloc_test.cc
  LIBS sim)
endif()

add_test(NAME build_info_test
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/engine/build_info_test.sh ${CMAKE_COMMAND}
                 ${CMAKE_SOURCE_DIR})

add_test(NAME sim_trace_cli_test
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sim/trace_cli_test.sh $<TARGET_FILE:im3hrl>)

# The result schema analysis/ reads is the one the engine writes by (engine/results/
# result_schema.h): after a change there, `build/im3hrl schema > analysis/result_schema.json`.
add_test(NAME result_schema_json
         COMMAND sh -c "$0 schema | diff - $1" $<TARGET_FILE:im3hrl>
                 ${CMAKE_SOURCE_DIR}/analysis/result_schema.json)

# Benchmark-only programs (never dependencies of the engine or the tests).
add_subdirectory(bench)

# The allowed include directions between folders (docs/architecture.md): the real tree has none
# that break them, and the checker finds each of the five planted in tests/include_check/.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME include_directions
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/scripts/check_includes.py
                 ${CMAKE_SOURCE_DIR})
add_test(NAME include_directions_catch_planted
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/scripts/check_includes.py
                 --expect-violations 5 ${CMAKE_SOURCE_DIR}/tests/include_check/planted)
