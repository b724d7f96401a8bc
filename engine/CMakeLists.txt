add_library(engine
  # core/: the interfaces (agent, env, episode, schedule) and the primitives under everything.
  core/agent.cc
  core/chunk_reducer.cc
  core/check.cc
  core/rng.cc
  core/schedule.cc
  core/modular_goal_env.cc
  core/parallel_for.cc
  core/team.cc
  core/build_info_runtime.cc
  core/state_archive.cc
  # spec/: reading specs (toml++ stays in here) and the registry of algorithms and envs.
  spec/spec_reader.cc
  spec/spec.cc
  spec/spec_file.cc
  spec/spec_defaults.cc
  spec/spec_diff.cc
  spec/registry.cc
  # results/: HDF5 helpers and the result files (write, read, merge, reuse, final evaluation).
  results/hdf5_util.cc
  results/hdf5_archive.cc
  results/isolated.cc
  results/content_digest.cc
  results/result_writer.cc
  results/result_reader.cc
  results/result_schema.cc
  results/series_io.cc
  results/status.cc
  results/result_reuse.cc
  results/result_merge.cc
  results/output_lock.cc
  results/final_evaluation.cc
  # run/: the trial and experiment runners, checkpoints, progress.
  run/trial_runner.cc
  run/trial_checkpoint.cc
  run/checkpoint_dir.cc
  run/experiment_runner.cc
  run/progress.cc
  ${IM3HRL_BUILD_INFO_CC})
add_dependencies(engine im3hrl_build_info)
set_source_files_properties(${IM3HRL_BUILD_INFO_CC} PROPERTIES GENERATED TRUE)
target_include_directories(engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(engine PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus HDF5::HDF5
                      Threads::Threads)
if(IM3HRL_HAVE_MPI)
  target_sources(engine PRIVATE core/mpi_team.cc)
  target_link_libraries(engine PRIVATE MPI::MPI_CXX)
else()
  target_sources(engine PRIVATE core/no_mpi_team.cc)
endif()
# OpenMP spreads one trial's work over threads (engine/core/parallel_for.h); without it, one thread.
if(OpenMP_CXX_FOUND)
  target_link_libraries(engine PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(engine PUBLIC IM3HRL_HAVE_OPENMP=1)
else()
  target_compile_definitions(engine PUBLIC IM3HRL_HAVE_OPENMP=0)
endif()
