# The program: cli/ (main, the commands, the registry naming every implementation) and bench/
# (the `bench` subcommands); the spec files stay beside them, where users look for them.
add_library(experiments
  cli/registry.cc
  cli/command_line.cc
  cli/bench_commands.cc
  cli/commands.cc
  cli/mpi_run.cc
  cli/arm_commands.cc
  cli/expert_commands.cc
  bench/bench_nn.cc
  bench/bench_memory.cc
  bench/bench_fgrs.cc
  bench/bench_scale.cc
  bench/im3hrl_update.cc
  bench/im3hrl_breakdown.cc)
target_link_libraries(experiments PUBLIC engine sim algorithms CLI11::CLI11)
# Where `im3hrl bench nn` looks for the libtorch side (built by tests/bench when libtorch exists).
set_source_files_properties(bench/bench_nn.cc PROPERTIES COMPILE_DEFINITIONS
  IM3HRL_TORCH_BENCH_PATH="${CMAKE_BINARY_DIR}/tests/bench/torch_nn_bench")

add_executable(im3hrl cli/main.cc)
target_link_libraries(im3hrl PRIVATE experiments CLI11::CLI11)
set_target_properties(im3hrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
