add_library(engine
  agent.cc
  check.cc
  rng.cc
  spec_reader.cc
  spec.cc
  schedule.cc
  registry.cc
  modular_goal_env.cc
  trial_runner.cc
  parallel_for.cc
  team.cc
  trial_checkpoint.cc
  hdf5_util.cc
  result_writer.cc
  result_reader.cc
  result_reuse.cc
  result_merge.cc
  output_lock.cc
  final_evaluation.cc
  experiment_runner.cc
  progress.cc
  build_info_runtime.cc
  ${IM3HRL_BUILD_INFO_CC})
add_dependencies(engine im3hrl_build_info)
set_source_files_properties(${IM3HRL_BUILD_INFO_CC} PROPERTIES GENERATED TRUE)
target_include_directories(engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(engine PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus HDF5::HDF5
                      Threads::Threads)
if(IM3HRL_HAVE_MPI)
  target_sources(engine PRIVATE mpi_team.cc)
  target_link_libraries(engine PRIVATE MPI::MPI_CXX)
else()
  target_sources(engine PRIVATE no_mpi_team.cc)
endif()
# OpenMP spreads one trial's work over threads (engine/parallel_for.h); without it, one thread.
if(OpenMP_CXX_FOUND)
  target_link_libraries(engine PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(engine PUBLIC IM3HRL_HAVE_OPENMP=1)
else()
  target_compile_definitions(engine PUBLIC IM3HRL_HAVE_OPENMP=0)
endif()
