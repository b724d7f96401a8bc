add_library(experiments
  registry.cc
  commands.cc
  mpi_run.cc
  bench_nn.cc
  bench_memory.cc
  bench_fgrs.cc
  bench_scale.cc
  arm_commands.cc
  expert_commands.cc)
target_link_libraries(experiments PUBLIC engine sim algorithms)
# Where `im3hrl bench nn` looks for the libtorch side (built by tests/bench when libtorch exists).
set_source_files_properties(bench_nn.cc PROPERTIES COMPILE_DEFINITIONS
  IM3HRL_TORCH_BENCH_PATH="${CMAKE_BINARY_DIR}/tests/bench/torch_nn_bench")

add_executable(im3hrl main.cc)
target_link_libraries(im3hrl PRIVATE experiments CLI11::CLI11)
set_target_properties(im3hrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
